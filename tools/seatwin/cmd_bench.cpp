// `seatwin bench X …` and the studies: forwarded to the sibling executables seatwin-bench and
// seatwin-study (cmd_bench.h), so that no benchmark or study code is part of the seatwin executable.
#include "tools/seatwin/cmd_bench.h"

#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <system_error>

#include "sim/error.h"
#include "tools/seatwin/command.h"

namespace seatwin::tools {

std::filesystem::path SiblingExecutable(const std::string& name) {
  std::error_code ec;
  const std::filesystem::path self = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (ec)
    throw sim::InputError(sim::FileLocation{"/proc/self/exe"}, "cannot locate the seatwin executable: " + ec.message());
  return self.parent_path() / name;
}

namespace {

[[noreturn]] void Exec(const std::string& executable, const std::vector<std::string>& args) {
  const std::filesystem::path path = SiblingExecutable(executable);
  if (access(path.c_str(), X_OK) != 0)
    throw sim::InputError(sim::FileLocation{path.string()}, "this command runs the executable '" + executable +
                                                                "' next to seatwin, which is missing (build the " +
                                                                executable + " target)");
  // argv[0] the bare name: the sibling's usage lines read "seatwin-bench rays …", not a build path
  std::vector<char*> argv;
  std::string argv0 = executable;
  argv.push_back(argv0.data());
  std::vector<std::string> copy = args;
  for (std::string& a : copy) argv.push_back(a.data());
  argv.push_back(nullptr);
  std::fflush(stdout);
  std::fflush(stderr);
  execv(path.c_str(), argv.data());
  throw sim::InputError(sim::FileLocation{path.string()}, "cannot run " + executable + ": " + std::strerror(errno));
}

}  // namespace

CLI::App* AddForwardingCommand(CLI::App& parent, const std::string& name, const std::string& description,
                               const std::string& executable, const std::vector<std::string>& forwarded_path) {
  CLI::App* sub = parent.add_subcommand(name, description + " [runs " + executable + "]");
  sub->set_help_flag();   // --help goes to the sibling
  sub->prefix_command();  // every argument after the subcommand is left for the sibling
  sub->callback([sub, executable, forwarded_path] {
    std::vector<std::string> args = forwarded_path;
    for (const std::string& a : sub->remaining()) args.push_back(a);
    Exec(executable, args);
  });
  return sub;
}

void RegisterBenchForwarding(CLI::App& bench) {
  const std::pair<const char*, const char*> benches[] = {
      {"rays", "Ray throughput on the 1 km² seabed and the harbour, API vs raw Embree"},
      {"mbes", "Multibeam: pings/s for 512 beams x {1, 11, 114} sub-rays at 10 and 60 m, cost over raw ray tracing"},
      {"mbes-survey", "Multibeam of a scenario over its world: CPU per ping on one thread, and of its ray queries"},
      {"laser", "Laser scanner: triangulation models, forward projection, image formation"},
      {"picp", "pICP association time against n and registration time/error"},
      {"picp-real", "pICP on the submap pairs of a finished run against the true relative pose"},
      {"vehicle", "Real-time factor of vehicle dynamics + navigation sensors on a 1-hour lawnmower survey"}};
  for (const auto& [name, description] : benches)
    AddForwardingCommand(bench, name, description, "seatwin-bench", {name});
}

}  // namespace seatwin::tools
