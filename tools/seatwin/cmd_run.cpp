// Commands: run, validate, version.
#include <fcntl.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <string>
#include <vector>

#include "scenarios/preflight.h"
#include "scenarios/run_eval.h"
#include "scenarios/runner.h"
#include "scenarios/scenario.h"
#include "sim/dataset.h"
#include "sim/run_directory.h"
#include "tools/seatwin/cmd_mcap.h"
#include "tools/seatwin/command.h"
#include "tools/seatwin/progress.h"

namespace seatwin::tools {

namespace {

// the output rule (sim/run_directory.h), in the help of every command with --out
constexpr const char* kOutRule =
    "--out: seatwin never deletes what it did not create. The run is written to DIR.partial and renamed to DIR\n"
    "when complete. DIR (trailing slashes, '.', '..' and symlinks resolved first) must not exist, or be an\n"
    "empty folder; a non-empty DIR is refused (exit 2, nothing touched) unless --overwrite is given and DIR is\n"
    "a seatwin run directory (its manifest.json says so), which is then replaced at the end. DIR may never be\n"
    "an input (the scenario, its assets, the dataset), hold one or lie inside one, even with --overwrite.\n"
    "A leftover DIR.partial is removed only when seatwin made it; an error removes the run's own.";

std::string UtcNow() {
  const std::time_t t = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof(buf), "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

std::string XmlEscape(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

// JUnit XML: one testcase per expectation
std::string JUnitXml(const std::string& suite, const std::vector<scenarios::ExpectationResult>& results) {
  int failures = 0;
  for (const auto& r : results) failures += !r.passed;
  std::string x = "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
  x += "<testsuite name=\"" + XmlEscape(suite) + "\" tests=\"" + std::to_string(results.size()) + "\" failures=\"" +
       std::to_string(failures) + "\">\n";
  for (const auto& r : results) {
    x += "  <testcase classname=\"" + XmlEscape(suite) + "\" name=\"" + XmlEscape(r.expectation.metric) + "\"";
    if (r.passed) {
      x += "/>\n";
    } else {
      x += ">\n    <failure message=\"" + XmlEscape(r.message) + "\"/>\n  </testcase>\n";
    }
  }
  x += "</testsuite>\n";
  return x;
}

}  // namespace

void PrintMetricsTable(const std::map<std::string, double>& metrics) {
  // the headline figures side by side: dead reckoning, SLAM, USBL-aided
  const char* rows[] = {"ate_rmse_m", "rpe_rmse_m", "final_error_m",       "cbee",
                        "cells",      "grid_std_m", "map_to_truth_mean_m", "map_to_truth_p95_m"};
  std::printf("%-22s %12s %12s %12s\n", "metric", "dr", "slam", "usbl");
  for (const char* r : rows) {
    std::printf("%-22s", r);
    for (const char* est : {"dr", "slam", "usbl"}) {
      const auto it = metrics.find(std::string(est) + "." + r);
      if (it == metrics.end())
        std::printf(" %12s", "-");
      else
        std::printf(" %12.4g", it->second);
    }
    std::printf("\n");
  }
}

std::string RenderReport(const std::filesystem::path& run_dir, bool quiet) {
  // the report is drawn by a Debian-python script (numpy + matplotlib); a missing interpreter is not fatal
  const std::filesystem::path script = std::filesystem::path(SEATWIN_SOURCE_DIR) / "tools/report/make_report.py";
  const std::string python = "/usr/bin/python3";
  if (!std::filesystem::exists(python) || !std::filesystem::exists(script))
    return "report skipped: " + python + " or " + script.string() + " not found";
  // fork/exec rather than a shell: the child gets SIGKILL when seatwin dies (even by kill -9), so it never
  // writes on into a partial run that a later run may reuse and commit
  std::vector<std::string> words = {python, script.string(), run_dir.string()};
  std::vector<char*> argv;
  for (auto& w : words) argv.push_back(w.data());
  argv.push_back(nullptr);
  std::fflush(nullptr);
  const pid_t parent = ::getpid();
  const pid_t pid = ::fork();
  if (pid < 0) return std::string("report not rendered: fork failed: ") + std::strerror(errno);
  if (pid == 0) {
    // (only async-signal-safe calls here.) PR_SET_PDEATHSIG fires when the forking thread exits: this is
    // called on the thread that runs the command. The getppid check covers a parent that died before the prctl.
    if (::prctl(PR_SET_PDEATHSIG, SIGKILL) != 0 || ::getppid() != parent) ::_exit(127);
    const int null_fd = ::open("/dev/null", O_WRONLY);
    if (null_fd >= 0) {
      ::dup2(null_fd, STDOUT_FILENO);
      if (quiet) ::dup2(null_fd, STDERR_FILENO);
    }
    ::execv(argv[0], argv.data());
    ::_exit(127);
  }
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0)
    if (errno != EINTR) return std::string("report not rendered: waitpid failed: ") + std::strerror(errno);
  if (WIFEXITED(status) && WEXITSTATUS(status) == 0) return std::string();
  if (WIFSIGNALED(status)) return "report script killed by signal " + std::to_string(WTERMSIG(status));
  return "report script failed (exit " + std::to_string(WEXITSTATUS(status)) + ")";
}

namespace {

constexpr const char* kMaxMemoryHelp =
    "Refuse a run estimated to need more memory, in GB (default: 80% of this machine's; 0 = no limit)";

// what a finished run prints: the metrics, warnings and expectations (quiet: only the failed expectations)
void PrintRunOutcome(const scenarios::RunResult& result, const sim::Diagnostics& diagnostics, bool quiet) {
  if (quiet) {
    // quiet still says why the exit code is 1
    for (const auto& e : result.expectations)
      if (!e.passed) std::fprintf(stderr, "seatwin: expectation FAILED: %s\n", e.message.c_str());
  } else {
    if (result.metrics.count("dr.ate_rmse_m")) PrintMetricsTable(result.metrics);
    for (const auto& [kind, count] : diagnostics.Counts())
      std::fprintf(stderr, "seatwin: warning %s ×%lld\n", kind.c_str(), static_cast<long long>(count));
    if (!result.expectations.empty()) {
      std::printf("%-6s %s\n", "result", "expectation");
      for (const auto& e : result.expectations) std::printf("%-6s %s\n", e.passed ? "PASS" : "FAIL", e.message.c_str());
    }
  }
}

void RegisterRun(CLI::App& app, CommandContext& ctx) {
  // seatwin run [SCENARIO.yaml] --out DIR
  struct RunArgs {
    std::string scenario;
    std::string out;
    std::uint64_t seed = 0;
    int threads = 1;
    bool quiet = false;
    bool overwrite = false;
    bool mcap = false;
    bool no_report = false;
    std::string junit;
    double max_memory_gb = -1.0;
  };
  auto args = std::make_shared<RunArgs>();
  CLI::App* run = app.add_subcommand("run",
                                     "Run a scenario (the embedded default without a file) into a run directory");
  run->add_option("scenario", args->scenario, "Scenario YAML file (default: the embedded default scenario)");
  run->add_option("--out", args->out, "Run directory to create (see the rule below)")->required();
  run->add_flag("--overwrite", args->overwrite, "Replace a previous seatwin run at --out (never anything else)");
  CLI::Option* seed_opt = run->add_option("--seed", args->seed, "Override the scenario's random_seed");
  run->add_option("--threads", args->threads, "Worker threads (results are identical for any count)")
      ->check(CLI::Range(1, 256));
  run->add_flag("--quiet", args->quiet, "No progress output");
  run->add_flag("--mcap", args->mcap, "Also write the run as a ROS 2 MCAP bag, DIR/run.mcap (docs/mcap.md)");
  run->add_flag("--no-report", args->no_report, "Do not render report/ (the PNG plots and the HTML page)");
  run->add_option("--junit", args->junit, "Write the expectation results as JUnit XML to this file");
  run->add_option("--max-memory-gb", args->max_memory_gb, kMaxMemoryHelp)->check(CLI::NonNegativeNumber);
  run->footer(kOutRule);
  run->callback([args, seed_opt, &ctx] {
    const scenarios::Scenario scenario = args->scenario.empty() ? scenarios::DefaultScenario()
                                                                : scenarios::LoadScenarioFile(args->scenario);
    Progress progress(args->quiet);
    scenarios::RunOptions options;
    options.out_dir = args->out;
    options.overwrite = args->overwrite;
    if (!args->scenario.empty()) options.inputs.emplace_back(args->scenario);
    if (seed_opt->count() > 0) options.seed = args->seed;
    options.threads = args->threads;
    if (args->max_memory_gb >= 0.0) options.preflight.max_memory_gb = args->max_memory_gb;
    options.seatwin_version = SEATWIN_VERSION;
    options.source_revision = SEATWIN_GIT_REV;
    options.created_utc = UtcNow();
    options.progress = [&progress](double f, const std::string& stage) { progress.Update(f, stage); };
    sim::Diagnostics diagnostics;
    options.before_commit = [&](const std::filesystem::path& partial) {
      if (args->mcap) {
        progress.Update(0.96, "mcap");
        WriteRunMcap(partial);
      }
      if (args->no_report) return;
      progress.Update(0.97, "report");
      const std::string problem = RenderReport(partial, args->quiet);
      if (!problem.empty()) diagnostics.Warn("report.not_rendered", problem);
    };
    const scenarios::RunResult result = scenarios::Run(scenario, options, &diagnostics);
    progress.Finish();
    if (!args->junit.empty()) sim::WriteFile(args->junit, JUnitXml(scenario.name, result.expectations));
    PrintRunOutcome(result, diagnostics, args->quiet);
    const std::string abs_dir = result.run_dir.string();  // (normalised by the run directory)
    std::printf("run written to %s\n", abs_dir.c_str());
    if (std::filesystem::exists(result.run_dir / "report/index.html"))
      std::printf("report: %s/report/index.html\n", abs_dir.c_str());
    if (!result.all_expectations_passed()) ctx.exit_code = 1;
  });
}

void RegisterValidate(CLI::App& app) {
  // seatwin validate FILE: everything `run` would refuse, short of running
  auto validate_file = std::make_shared<std::string>();
  auto validate_memory_gb = std::make_shared<double>(-1.0);
  CLI::App* validate = app.add_subcommand("validate",
                                          "Check a scenario file without running it (everything run checks)");
  validate->add_option("file", *validate_file, "Scenario YAML file")->required();
  validate->add_option("--max-memory-gb", *validate_memory_gb, kMaxMemoryHelp)->check(CLI::NonNegativeNumber);
  validate->callback([validate_file, validate_memory_gb] {
    const scenarios::Scenario s = scenarios::LoadScenarioFile(*validate_file);
    scenarios::PreflightOptions preflight;
    if (*validate_memory_gb >= 0.0) preflight.max_memory_gb = *validate_memory_gb;
    const scenarios::PreflightReport report = scenarios::Preflight(s, preflight);
    std::printf("%s: valid (scenario '%s', seed %llu); estimated peak memory: %s\n", validate_file->c_str(),
                s.name.c_str(), static_cast<unsigned long long>(s.random_seed), report.memory.ToString().c_str());
  });
}

void RegisterDatasetCommands(CLI::App& app) {
  // seatwin scenario print-default
  CLI::App* print_default = app.add_subcommand("default-scenario", "Print the embedded default scenario, resolved");
  print_default->callback([] { std::fputs(scenarios::SaveScenario(scenarios::DefaultScenario()).c_str(), stdout); });

  // seatwin slam DATASET --out DIR
  struct SlamArgs {
    std::string dataset;
    std::string out;
    bool overwrite = false;
  };
  auto slam_args = std::make_shared<SlamArgs>();
  CLI::App* slam = app.add_subcommand("slam",
                                      "Run the SLAM pipeline on a dataset's measurements and beliefs (never truth/)");
  slam->add_option("dataset", slam_args->dataset, "A run directory in seatwin's dataset format")->required();
  slam->add_option("--out", slam_args->out, "Where to write est/ (never the dataset, nor around it; see below)")
      ->required();
  slam->add_flag("--overwrite", slam_args->overwrite, "Replace a previous seatwin run at --out (never anything else)");
  slam->footer(kOutRule);
  slam->callback([slam_args] {
    const auto est = scenarios::RunSlamOnDataset(slam_args->dataset, slam_args->out, SEATWIN_VERSION,
                                                 slam_args->overwrite);
    std::printf("%zu pings, %zu submaps, %d/%d registrations accepted\n", est.dr.size(), est.submaps.size(),
                est.registrations_accepted, est.registrations_attempted);
    std::printf("estimates written to %s/est\n", sim::NormalisedPath(slam_args->out).string().c_str());
  });

  // seatwin eval RUN_DIR
  auto eval_dir = std::make_shared<std::string>();
  CLI::App* eval = app.add_subcommand("eval",
                                      "Re-score a finished run against its truth and rewrite metrics.json and report/");
  eval->add_option("run_dir", *eval_dir, "A finished run directory")->required();
  eval->callback([eval_dir] {
    const auto metrics = scenarios::EvaluateRunDirectory(*eval_dir);
    PrintMetricsTable(metrics);
    const std::string problem = RenderReport(*eval_dir, false);
    if (!problem.empty()) std::fprintf(stderr, "seatwin: warning: %s\n", problem.c_str());
  });

  // seatwin version
  CLI::App* version = app.add_subcommand("version", "Print the version and source revision");
  version->callback([] {
    std::printf("seatwin %s%s%s\n", SEATWIN_VERSION, std::string(SEATWIN_GIT_REV).empty() ? "" : " (",
                std::string(SEATWIN_GIT_REV).empty() ? "" : (std::string(SEATWIN_GIT_REV) + ")").c_str());
  });
}

}  // namespace

void RegisterRunCommands(CLI::App& app, CLI::App& /*bench*/, CommandContext& ctx) {
  RegisterRun(app, ctx);
  RegisterValidate(app);
  RegisterDatasetCommands(app);
}

}  // namespace seatwin::tools
