// Commands of the scene family (registered from main.cpp).
#include "tools/seatwin/command.h"

namespace seatwin::tools {

void RegisterSceneCommands(CLI::App& /*app*/, CLI::App& /*bench*/, CommandContext& /*ctx*/) {}

}  // namespace seatwin::tools
