// Commands of the vehicle family (registered from main.cpp).
#include "tools/seatwin/command.h"

namespace seatwin::tools {

void RegisterVehicleCommands(CLI::App& /*app*/, CLI::App& /*bench*/, CommandContext& /*ctx*/) {}

}  // namespace seatwin::tools
