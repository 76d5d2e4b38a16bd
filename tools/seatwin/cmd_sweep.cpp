// Commands: sweep plan, sweep run, sweep shard, sweep collect, sweep submit (sweeps/, docs/sweeps.md).
#include "tools/seatwin/cmd_sweep.h"

#include <unistd.h>

#include <cstdio>
#include <memory>
#include <string>
#include <thread>

#include "sim/dataset.h"
#include "sweeps/collect.h"
#include "sweeps/local_runner.h"
#include "sweeps/plan.h"
#include "sweeps/submit.h"
#include "sweeps/sweep_file.h"
#include "tools/seatwin/cmd_bench.h"

namespace seatwin::tools {

namespace {

std::filesystem::path Self() { return SiblingExecutable("seatwin"); }

void RegisterPlan(CLI::App& sweep) {
  struct Args {
    std::string file, out;
    bool no_report = false;
  };
  auto args = std::make_shared<Args>();
  CLI::App* plan = sweep.add_subcommand("plan", "Expand a sweep file into numbered shard scenarios in DIR");
  plan->add_option("sweep", args->file, "Sweep YAML file")->required();
  plan->add_option("--out", args->out, "Folder to create (must not exist or be empty)")->required();
  plan->add_flag("--no-report", args->no_report,
                 "Shards skip their run reports (seatwin run --no-report; the sweep's own report is unaffected)");
  plan->callback([args] {
    const sweeps::SweepFile sweep = sweeps::LoadSweepFile(args->file);
    const sweeps::Plan p = sweeps::WritePlan(sweep, sim::ReadFile(args->file), args->out, !args->no_report);
    std::printf("%zu shards (%d combinations x %d seeds) planned in %s\n", p.shards.size(),
                sweeps::CombinationCount(sweep), sweep.seed_count, p.dir.string().c_str());
  });
}

void RegisterRun(CLI::App& sweep, CommandContext& ctx) {
  struct Args {
    std::string dir;
    int jobs = 0;
  };
  auto args = std::make_shared<Args>();
  CLI::App* run = sweep.add_subcommand("run", "Run a planned sweep's incomplete shards as local worker processes");
  run->add_option("dir", args->dir, "A planned sweep (seatwin sweep plan)")->required();
  run->add_option("--jobs", args->jobs, "Worker processes, each a `seatwin run --threads 1` (default: the cores)")
      ->check(CLI::Range(1, 4096));
  run->callback([args, &ctx] {
    const sweeps::Plan plan = sweeps::ReadPlan(args->dir);
    sweeps::LocalRunOptions options;
    options.seatwin = Self();
    options.jobs = args->jobs > 0 ? args->jobs : std::max(1u, std::thread::hardware_concurrency());
    options.on_event = [](const std::string& line) {
      std::printf("%s\n", line.c_str());
      std::fflush(stdout);
    };
    const sweeps::LocalRunSummary s = sweeps::RunShardsLocally(plan, options);
    using sweeps::ShardStatus;
    std::printf("%d skipped (complete), %d completed, %d completed with a failed expectation, %d failed\n",
                s.Count(ShardStatus::kSkipped), s.Count(ShardStatus::kCompleted),
                s.Count(ShardStatus::kExpectationsFailed), s.Count(ShardStatus::kFailed));
    for (int i : s.Failed())
      std::printf("failed: %s (%s; log %s)\n", plan.ShardName(i).c_str(), s.outcomes[i].last_problem.c_str(),
                  plan.LogPath(i).string().c_str());
    if (!s.Failed().empty()) ctx.exit_code = 1;
  });
}

void RegisterShard(CLI::App& sweep, CommandContext& ctx) {
  struct Args {
    std::string dir;
    int index = 0;
  };
  auto args = std::make_shared<Args>();
  CLI::App* shard = sweep.add_subcommand("shard", "Run one shard of a planned sweep (what an array task runs)");
  shard->add_option("dir", args->dir, "A planned sweep")->required();
  shard->add_option("index", args->index, "The shard index (0-based)")->required()->check(CLI::NonNegativeNumber);
  shard->callback([args, &ctx] {
    const sweeps::Plan plan = sweeps::ReadPlan(args->dir);
    if (args->index >= static_cast<int>(plan.shards.size()))
      throw sim::InputError(sim::FileLocation{}, "index", "a shard index below " + std::to_string(plan.shards.size()),
                            std::to_string(args->index));
    sweeps::LocalRunOptions options;
    options.seatwin = Self();
    const sweeps::ShardOutcome o = sweeps::RunShard(plan, args->index, options);
    const char* what = o.status == sweeps::ShardStatus::kSkipped     ? "already complete"
                       : o.status == sweeps::ShardStatus::kFailed    ? "FAILED"
                       : o.status == sweeps::ShardStatus::kCompleted ? "done"
                                                                     : "done (an expectation failed)";
    std::printf("%s %s%s\n", plan.ShardName(args->index).c_str(), what,
                o.status == sweeps::ShardStatus::kFailed ? (" (" + o.last_problem + ")").c_str() : "");
    if (o.status == sweeps::ShardStatus::kFailed) ctx.exit_code = 1;
  });
}

void RegisterCollect(CLI::App& sweep) {
  struct Args {
    std::string dir;
    bool no_report = false;
  };
  auto args = std::make_shared<Args>();
  CLI::App* collect = sweep.add_subcommand("collect",
                                           "Aggregate the shards' metrics into sweep.csv, sweep.json, report/");
  collect->add_option("dir", args->dir, "A planned sweep")->required();
  collect->add_flag("--no-report", args->no_report, "Only the tables (no PNG plots, no HTML page)");
  collect->callback([args] {
    const sweeps::Plan plan = sweeps::ReadPlan(args->dir);
    const sweeps::Collected c = sweeps::CollectSweep(plan);
    std::printf("%d of %d shards collected into %s/sweep.csv and sweep.json\n",
                c.shard_count - static_cast<int>(c.missing.size()), c.shard_count, plan.dir.string().c_str());
    if (!c.missing.empty()) std::fprintf(stderr, "seatwin: warning: %zu shards incomplete\n", c.missing.size());
    if (args->no_report) return;
    const std::string problem = sweeps::RenderSweepReport(plan);
    if (!problem.empty())
      std::fprintf(stderr, "seatwin: warning: %s\n", problem.c_str());
    else
      std::printf("report: %s/report/index.html\n", plan.dir.string().c_str());
  });
}

void RegisterSubmit(CLI::App& sweep) {
  struct Args {
    std::string dir;
    sweeps::SlurmOptions slurm;
    sweeps::KubernetesOptions k8s;
    bool no_submit = false;
    bool kubernetes = false;
  };
  auto args = std::make_shared<Args>();
  CLI::App* submit = sweep.add_subcommand("submit",
                                          "Write and submit an sbatch --array job (or a Kubernetes Indexed Job)");
  submit->add_option("dir", args->dir, "A planned sweep on a file system the nodes share")->required();
  submit->add_option("--partition", args->slurm.partition, "Slurm partition");
  submit->add_option("--array-parallel", args->slurm.array_parallel, "At most K array tasks at once")
      ->check(CLI::Range(1, 1000000));
  submit->add_option("--time", args->slurm.time_limit, "Time limit per task (sbatch --time)");
  submit->add_flag("--no-submit", args->no_submit, "Only write the job script");
  submit->add_flag("--kubernetes", args->kubernetes, "Write DIR/kubernetes/job.yaml (an Indexed Job) instead");
  submit->add_option("--image", args->k8s.image, "Kubernetes: container image with seatwin on PATH");
  submit->add_option("--claim", args->k8s.claim, "Kubernetes: persistent volume claim holding DIR");
  submit->add_option("--mount", args->k8s.mount, "Kubernetes: mount path of the claim (default: DIR)");
  submit->callback([args] {
    const sweeps::Plan plan = sweeps::ReadPlan(args->dir);
    if (args->kubernetes) {
      args->k8s.parallelism = args->slurm.array_parallel;
      const auto file = sweeps::WriteKubernetesJob(plan, args->k8s);
      std::printf("Kubernetes Indexed Job (%zu completions) written to %s (kubectl apply -f it)\n", plan.shards.size(),
                  file.string().c_str());
      return;
    }
    args->slurm.seatwin = Self();
    const auto script = sweeps::WriteSlurmScript(plan, args->slurm);
    std::printf("job script: %s\n", script.string().c_str());
    if (args->no_submit) return;
    const std::string id = sweeps::SubmitSlurmScript(script);
    std::printf("submitted job %s\n", id.c_str());
  });
}

}  // namespace

void RegisterSweepCommands(CLI::App& app, CommandContext& ctx) {
  CLI::App* sweep = app.add_subcommand("sweep", "Monte-Carlo sweeps: plan, run (local or Slurm), collect statistics");
  sweep->require_subcommand(1);
  RegisterPlan(*sweep);
  RegisterRun(*sweep, ctx);
  RegisterShard(*sweep, ctx);
  RegisterCollect(*sweep);
  RegisterSubmit(*sweep);
}

}  // namespace seatwin::tools
