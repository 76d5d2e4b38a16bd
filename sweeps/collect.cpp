#include "sweeps/collect.h"

#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>
#include <set>

#include "sim/dataset.h"
#include "sim/error.h"
#include "sweeps/local_runner.h"

namespace seatwin::sweeps {

namespace fs = std::filesystem;

namespace {

const char* const kLowerIsBetter[] = {"ate_rmse_m", "rpe_rmse_m", "final_error_m",       "cbee",
                                      "cells",      "grid_std_m", "map_to_truth_mean_m", "map_to_truth_p95_m"};

// the NEES families of metrics.json (docs/metrics.md): indicator name → the metrics' prefix
const std::pair<const char*, const char*> kNeesFamilies[] = {{"nees_consistent.dr", "dr.nees_mean"},
                                                             {"nees_consistent.slam", "slam.nees_mean"},
                                                             {"nees_consistent.picp", "slam.picp_nees_mean"}};

// metrics.json plus the slam_beats_dr.X and nees_consistent.E indicators
std::map<std::string, double> WithWins(const std::map<std::string, double>& m) {
  std::map<std::string, double> out = m;
  for (const auto& [name, prefix] : kNeesFamilies) {
    const auto mean = m.find(prefix), lo = m.find(std::string(prefix) + "_lo95"),
               hi = m.find(std::string(prefix) + "_hi95");
    if (mean == m.end() || lo == m.end() || hi == m.end()) continue;
    if (!std::isfinite(mean->second) || !std::isfinite(lo->second) || !std::isfinite(hi->second)) continue;
    out[name] = lo->second <= mean->second && mean->second <= hi->second ? 1.0 : 0.0;
  }
  for (const char* x : kLowerIsBetter) {
    const auto dr = m.find(std::string("dr.") + x);
    const auto slam = m.find(std::string("slam.") + x);
    if (dr == m.end() || slam == m.end() || !std::isfinite(dr->second) || !std::isfinite(slam->second)) continue;
    out[std::string("slam_beats_dr.") + x] = slam->second < dr->second ? 1.0 : 0.0;
  }
  return out;
}

CollectedGroup Group(const Plan& plan, const std::vector<ShardMetrics>& metrics, const std::vector<int>& members,
                     std::string axis, std::string value) {
  CollectedGroup g{std::move(axis), std::move(value), {}};
  std::map<std::string, std::vector<double>> values;
  for (int i : members) {
    if (!metrics[i].complete) continue;
    for (const auto& [name, v] : WithWins(metrics[i].metrics)) {
      std::vector<double>& column = values[name];
      if (std::isfinite(v)) column.push_back(v);
    }
  }
  for (const auto& [name, column] : values)
    g.metrics[name] = Summarise(column, plan.statistics.bootstrap_resamples, plan.statistics.bootstrap_seed);
  return g;
}

std::string Num(double v) { return sim::FormatDouble(v); }

std::string CsvField(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

nlohmann::ordered_json JsonNumber(double v) {
  return std::isfinite(v) ? nlohmann::ordered_json(v) : nlohmann::ordered_json(nullptr);
}

}  // namespace

Collected Aggregate(const Plan& plan, const std::vector<ShardMetrics>& metrics) {
  Collected c;
  c.shard_count = static_cast<int>(plan.shards.size());
  std::vector<int> all;
  for (int i = 0; i < c.shard_count; ++i) {
    all.push_back(i);
    if (!metrics[i].complete) c.missing.push_back(i);
  }
  c.groups.push_back(Group(plan, metrics, all, "", ""));
  for (std::size_t a = 0; a < plan.axis_keys.size(); ++a) {
    std::vector<std::string> order;  // the values in their first appearance = the sweep file's order
    std::map<std::string, std::vector<int>> members;
    for (const PlannedShard& s : plan.shards) {
      if (!members.count(s.values[a])) order.push_back(s.values[a]);
      members[s.values[a]].push_back(s.index);
    }
    for (const std::string& v : order) c.groups.push_back(Group(plan, metrics, members[v], plan.axis_keys[a], v));
  }
  return c;
}

std::vector<ShardMetrics> ReadShardMetrics(const Plan& plan) {
  std::vector<ShardMetrics> out(plan.shards.size());
  for (std::size_t i = 0; i < plan.shards.size(); ++i) {
    if (!ShardComplete(plan, static_cast<int>(i))) continue;
    const fs::path file = plan.RunPath(static_cast<int>(i)) / "metrics.json";
    out[i].complete = true;
    try {
      const nlohmann::json j = nlohmann::json::parse(sim::ReadFile(file));
      for (const auto& [k, v] : j.items())
        out[i].metrics[k] = v.is_number() ? v.get<double>() : std::numeric_limits<double>::quiet_NaN();
    } catch (const nlohmann::json::exception& e) {
      throw sim::InputError(sim::FileLocation{file.string()}, std::string("malformed metrics: ") + e.what());
    }
  }
  return out;
}

std::string SweepCsv(const Collected& c) {
  std::string csv = "axis,value,metric,n,mean,median,std,ci95_low,ci95_high\n";
  for (const CollectedGroup& g : c.groups)
    for (const auto& [name, s] : g.metrics)
      csv += CsvField(g.axis) + "," + CsvField(g.value) + "," + name + "," + std::to_string(s.n) + "," + Num(s.mean) +
             "," + Num(s.median) + "," + Num(s.std) + "," + Num(s.ci_low) + "," + Num(s.ci_high) + "\n";
  return csv;
}

std::string SweepJson(const Plan& plan, const Collected& c) {
  nlohmann::ordered_json j;
  j["shards"] = c.shard_count;
  j["complete"] = c.shard_count - static_cast<int>(c.missing.size());
  j["missing"] = c.missing;
  j["axes"] = plan.axis_keys;
  j["bootstrap"] = {
      {"resamples", plan.statistics.bootstrap_resamples}, {"seed", plan.statistics.bootstrap_seed}, {"level", 0.95}};
  j["groups"] = nlohmann::ordered_json::array();
  for (const CollectedGroup& g : c.groups) {
    nlohmann::ordered_json m = nlohmann::ordered_json::object();
    for (const auto& [name, s] : g.metrics)
      m[name] = {{"n", s.n},
                 {"mean", JsonNumber(s.mean)},
                 {"median", JsonNumber(s.median)},
                 {"std", JsonNumber(s.std)},
                 {"ci95", {JsonNumber(s.ci_low), JsonNumber(s.ci_high)}}};
    j["groups"].push_back({{"axis", g.axis}, {"value", g.value}, {"metrics", m}});
  }
  return j.dump(1) + "\n";
}

std::string ShardsCsv(const Plan& plan, const std::vector<ShardMetrics>& metrics) {
  std::set<std::string> names;
  for (const ShardMetrics& m : metrics)
    for (const auto& [k, v] : WithWins(m.metrics)) names.insert(k);
  std::string csv = "index,seed";
  for (const std::string& a : plan.axis_keys) csv.append(",").append(CsvField(a));
  csv += ",complete";
  for (const std::string& n : names) csv.append(",").append(n);
  csv += "\n";
  for (const PlannedShard& s : plan.shards) {
    csv += std::to_string(s.index) + "," + std::to_string(s.seed);
    for (const std::string& v : s.values) csv.append(",").append(CsvField(v));
    const ShardMetrics& m = metrics[s.index];
    csv += m.complete ? ",1" : ",0";
    const std::map<std::string, double> all = WithWins(m.metrics);
    for (const std::string& n : names) {
      const auto it = all.find(n);
      csv.append(",").append((it == all.end() ? std::string() : Num(it->second)));
    }
    csv += "\n";
  }
  return csv;
}

Collected CollectSweep(const Plan& plan) {
  const std::vector<ShardMetrics> metrics = ReadShardMetrics(plan);
  const Collected c = Aggregate(plan, metrics);
  sim::WriteFile(plan.dir / "shards.csv", ShardsCsv(plan, metrics));
  sim::WriteFile(plan.dir / "sweep.csv", SweepCsv(c));
  sim::WriteFile(plan.dir / "sweep.json", SweepJson(plan, c));
  return c;
}

std::string RenderSweepReport(const Plan& plan) {
  const fs::path script = fs::path(SEATWIN_SWEEPS_SOURCE_DIR) / "plot_sweep.py";
  const fs::path python = "/usr/bin/python3";
  if (!fs::exists(python) || !fs::exists(script))
    return "report skipped: " + python.string() + " or " + script.string() + " not found";
  const int pid = SpawnLogged(python, {script.string(), plan.dir.string()}, plan.dir / "logs" / "report.log");
  if (pid < 0) return "report not rendered: fork failed";
  int code = 0;
  const std::string problem = WaitChild(pid, &code);
  return problem.empty()
             ? ""
             : "report script failed (" + problem + "; see " + (plan.dir / "logs" / "report.log").string() + ")";
}

}  // namespace seatwin::sweeps
