// Commands of the slam family (registered from main.cpp).
#include "tools/seatwin/command.h"

namespace seatwin::tools {

void RegisterSlamCommands(CLI::App& /*app*/, CLI::App& /*bench*/, CommandContext& /*ctx*/) {}

}  // namespace seatwin::tools
