// Commands of the mbes family (registered from main.cpp).
#include "tools/seatwin/command.h"

namespace seatwin::tools {

void RegisterMbesCommands(CLI::App& /*app*/, CLI::App& /*bench*/, CommandContext& /*ctx*/) {}

}  // namespace seatwin::tools
