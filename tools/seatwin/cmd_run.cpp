// Commands: run, validate, version.
#include "tools/seatwin/command.h"

namespace seatwin::tools {

void RegisterRunCommands(CLI::App& /*app*/, CLI::App& /*bench*/, CommandContext& /*ctx*/) {}

}  // namespace seatwin::tools
