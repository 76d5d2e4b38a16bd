#include "sweeps/plan.h"

#include <cstdio>
#include <nlohmann/json.hpp>

#include "sim/dataset.h"
#include "sim/json_input.h"
#include "sim/run_directory.h"

namespace seatwin::sweeps {

namespace fs = std::filesystem;

std::string Plan::ShardName(int i) const {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "shard-%04d", i);
  return buf;
}
fs::path Plan::ScenarioPath(int i) const { return dir / "scenarios" / (ShardName(i) + ".yaml"); }
fs::path Plan::RunPath(int i) const { return dir / "runs" / ShardName(i); }
fs::path Plan::LogPath(int i) const { return dir / "logs" / (ShardName(i) + ".log"); }

namespace {

nlohmann::ordered_json PlanJson(const SweepFile& sweep, const Plan& plan) {
  nlohmann::ordered_json j;
  j["format"] = "seatwin-sweep-plan";
  j["version"] = 1;
  j["sweep_file"] = sweep.file.string();
  j["base"] = sweep.base.string();
  j["combine"] = sweep.combine == Combine::kZip ? "zip" : "cross";
  j["seeds"] = {{"from", sweep.seed_from}, {"count", sweep.seed_count}};
  j["axes"] = nlohmann::ordered_json::array();
  for (const Axis& a : sweep.axes) j["axes"].push_back({{"key", a.key}, {"values", a.values}});
  j["statistics"] = {{"bootstrap_resamples", sweep.statistics.bootstrap_resamples},
                     {"bootstrap_seed", sweep.statistics.bootstrap_seed}};
  j["shard_reports"] = plan.shard_reports;
  j["shards"] = nlohmann::ordered_json::array();
  for (const PlannedShard& s : plan.shards)
    j["shards"].push_back({{"index", s.index}, {"seed", s.seed}, {"values", s.values}});
  return j;
}

}  // namespace

Plan WritePlan(const SweepFile& sweep, const std::string& sweep_text, const fs::path& dir, bool shard_reports) {
  Plan plan;
  plan.shard_reports = shard_reports;
  plan.dir = sim::NormalisedPath(dir);
  std::error_code ec;
  if (fs::exists(plan.dir, ec) && (!fs::is_directory(plan.dir, ec) || !fs::is_empty(plan.dir, ec)))
    throw sim::InputError(sim::FileLocation{plan.dir.string()},
                          "--out: refusing a path that exists and is not an empty folder (seatwin never "
                          "deletes what it did not create)");
  for (const Axis& a : sweep.axes) plan.axis_keys.push_back(a.key);
  plan.statistics = sweep.statistics;
  // every shard is expanded (and refused combinations reported) before anything is written
  const int n = ShardCount(sweep);
  std::vector<std::string> scenarios(n);
  for (int i = 0; i < n; ++i) {
    const Shard s = ShardAt(sweep, i);
    plan.shards.push_back(PlannedShard{i, s.seed, s.values});
    scenarios[i] = ShardScenarioYaml(sweep, i);
  }
  fs::create_directories(plan.dir / "scenarios");
  fs::create_directories(plan.dir / "runs");
  fs::create_directories(plan.dir / "logs");
  sim::WriteFile(plan.dir / "sweep.yaml", sweep_text);
  for (int i = 0; i < n; ++i) sim::WriteFile(plan.ScenarioPath(i), scenarios[i]);
  sim::WriteFile(plan.dir / "plan.json", PlanJson(sweep, plan).dump(2) + "\n");  // last: a plan is complete
  return plan;
}

Plan ReadPlan(const fs::path& dir) {
  Plan plan;
  plan.dir = sim::NormalisedPath(dir);
  const fs::path file = plan.dir / "plan.json";
  if (!fs::is_regular_file(file))
    throw sim::InputError(sim::FileLocation{file.string()},
                          "not a planned sweep (no plan.json: run `seatwin sweep plan SWEEP.yaml --out DIR`)");
  try {
    const nlohmann::json j = nlohmann::json::parse(sim::ReadFile(file));
    if (j.at("format") != "seatwin-sweep-plan" || j.at("version") != 1)
      throw sim::InputError(sim::FileLocation{file.string()}, "format", "seatwin-sweep-plan version 1",
                            j.at("format").dump() + " version " + j.at("version").dump());
    for (const auto& a : j.at("axes")) plan.axis_keys.push_back(a.at("key").get<std::string>());
    const std::string f = file.string();
    const nlohmann::json& stats = j.at("statistics");
    plan.statistics.bootstrap_resamples = sim::JsonGet<int>(stats, "bootstrap_resamples", f,
                                                            "statistics.bootstrap_resamples");
    plan.statistics.bootstrap_seed = sim::JsonGet<std::uint64_t>(stats, "bootstrap_seed", f,
                                                                 "statistics.bootstrap_seed");
    plan.shard_reports = j.value("shard_reports", true);  // (absent from the plans of the first version)
    for (const auto& s : j.at("shards"))
      plan.shards.push_back(PlannedShard{sim::JsonGet<int>(s, "index", f, "shards[].index"),
                                         sim::JsonGet<std::uint64_t>(s, "seed", f, "shards[].seed"),
                                         s.at("values").get<std::vector<std::string>>()});
  } catch (const nlohmann::json::exception& e) {
    throw sim::InputError(sim::FileLocation{file.string()}, std::string("malformed plan: ") + e.what());
  }
  for (std::size_t i = 0; i < plan.shards.size(); ++i)
    if (plan.shards[i].index != static_cast<int>(i) || plan.shards[i].values.size() != plan.axis_keys.size())
      throw sim::InputError(sim::FileLocation{file.string()}, "malformed plan: shard " + std::to_string(i));
  return plan;
}

bool ShardComplete(const Plan& plan, int i) {
  const fs::path manifest = plan.RunPath(i) / "manifest.json";
  std::error_code ec;
  if (!fs::is_regular_file(manifest, ec)) return false;
  try {
    return sim::ManifestFromJson(sim::ReadFile(manifest), manifest.string()).complete;
  } catch (const std::exception&) {
    return false;
  }
}

std::vector<std::string> ShardRunArguments(const Plan& plan, int i) {
  std::vector<std::string> args = {
      "run", plan.ScenarioPath(i).string(), "--out", plan.RunPath(i).string(), "--threads", "1", "--quiet"};
  std::error_code ec;
  if (fs::exists(plan.RunPath(i), ec) && sim::IsSeatwinRunDirectory(plan.RunPath(i))) args.push_back("--overwrite");
  if (!plan.shard_reports) args.push_back("--no-report");
  return args;
}

}  // namespace seatwin::sweeps
