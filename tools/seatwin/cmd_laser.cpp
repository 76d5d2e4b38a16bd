// Commands of the laser family (registered from main.cpp).
#include "tools/seatwin/command.h"

namespace seatwin::tools {

void RegisterLaserCommands(CLI::App& /*app*/, CLI::App& /*bench*/, CommandContext& /*ctx*/) {}

}  // namespace seatwin::tools
