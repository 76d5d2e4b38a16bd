#include "manip/planner.h"

#include <algorithm>
#include <cmath>

#include <ompl/base/PlannerTerminationCondition.h>
#include <ompl/base/ProblemDefinition.h>
#include <ompl/base/ScopedState.h>
#include <ompl/base/SpaceInformation.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/datastructures/NearestNeighborsLinear.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/geometric/planners/rrt/RRTConnect.h>
#include <ompl/util/Console.h>

#include "sim/rng.h"

namespace seatwin::manip {
namespace {

namespace ob = ompl::base;
namespace og = ompl::geometric;

JointVector ToJoints(const ob::State* state, int dof) {
  const auto* values = state->as<ob::RealVectorStateSpace::StateType>()->values;
  return Eigen::Map<const JointVector>(values, dof);
}

/// Uniform, near and Gaussian samples of the joint box, every draw from one sim::Rng (file header).
class SeededJointSampler : public ob::StateSampler {
 public:
  SeededJointSampler(const ob::StateSpace* space, sim::Rng rng) : ob::StateSampler(space), rng_sim_(rng) {
    rng_.setLocalSeed(static_cast<std::uint_fast32_t>(rng_sim_.NextU64() >> 32));
    bounds_ = &space->as<ob::RealVectorStateSpace>()->getBounds();
  }

  void sampleUniform(ob::State* state) override {
    auto* values = state->as<ob::RealVectorStateSpace::StateType>()->values;
    for (std::size_t i = 0; i < bounds_->low.size(); ++i)
      values[i] = rng_sim_.Uniform(bounds_->low[i], bounds_->high[i]);
  }

  void sampleUniformNear(ob::State* state, const ob::State* near, double distance) override {
    auto* values = state->as<ob::RealVectorStateSpace::StateType>()->values;
    const auto* centre = near->as<ob::RealVectorStateSpace::StateType>()->values;
    for (std::size_t i = 0; i < bounds_->low.size(); ++i) {
      values[i] = rng_sim_.Uniform(std::max(bounds_->low[i], centre[i] - distance),
                                   std::min(bounds_->high[i], centre[i] + distance));
    }
  }

  void sampleGaussian(ob::State* state, const ob::State* mean, double sigma) override {
    auto* values = state->as<ob::RealVectorStateSpace::StateType>()->values;
    const auto* centre = mean->as<ob::RealVectorStateSpace::StateType>()->values;
    for (std::size_t i = 0; i < bounds_->low.size(); ++i) {
      values[i] = std::clamp(rng_sim_.Normal(centre[i], sigma), bounds_->low[i], bounds_->high[i]);
    }
  }

 private:
  sim::Rng rng_sim_;
  const ob::RealVectorBounds* bounds_;
};

std::shared_ptr<ob::SpaceInformation> MakeSpace(const JointVector& lower, const JointVector& upper,
                                                const StateValidity& valid, const PlannerOptions& options,
                                                const sim::Rng& rng) {
  const int dof = static_cast<int>(lower.size());
  auto space = std::make_shared<ob::RealVectorStateSpace>(dof);
  ob::RealVectorBounds bounds(dof);
  for (int i = 0; i < dof; ++i) {
    bounds.setLow(i, lower(i));
    bounds.setHigh(i, upper(i));
  }
  space->setBounds(bounds);
  space->setStateSamplerAllocator(
      [rng](const ob::StateSpace* s) { return std::make_shared<SeededJointSampler>(s, rng); });
  auto si = std::make_shared<ob::SpaceInformation>(space);
  si->setStateValidityChecker([&valid, dof](const ob::State* s) { return valid(ToJoints(s, dof)); });
  si->setStateValidityCheckingResolution(options.motion_step / space->getMaximumExtent());
  si->setup();
  return si;
}

}  // namespace

JointSpacePlanner::JointSpacePlanner(JointVector lower, JointVector upper, PlannerOptions options)
    : lower_(std::move(lower)), upper_(std::move(upper)), options_(options) {
  if (options_.stream == 0) options_.stream = sim::StreamId("manip.rrt_connect");
}

PlanResult JointSpacePlanner::Plan(const JointVector& start, const JointVector& goal, const StateValidity& valid,
                                   std::uint64_t plan_index) const {
  if (!valid(start)) return {PlanStatus::kInvalidStart, {}};
  if (!valid(goal)) return {PlanStatus::kInvalidGoal, {}};
  ompl::msg::noOutputHandler();  // OMPL logs through its console; library code never prints
  const int dof = static_cast<int>(lower_.size());
  const auto si = MakeSpace(lower_, upper_, valid, options_, sim::Rng(options_.seed, options_.stream, plan_index));
  ob::ScopedState<ob::RealVectorStateSpace> s(si->getStateSpace()), g(si->getStateSpace());
  for (int i = 0; i < dof; ++i) {
    s[i] = start(i);
    g[i] = goal(i);
  }
  auto problem = std::make_shared<ob::ProblemDefinition>(si);
  problem->setStartAndGoalStates(s, g);
  og::RRTConnect rrt(si);
  rrt.setRange(options_.range);
  rrt.setNearestNeighbors<ompl::NearestNeighborsLinear>();
  rrt.setProblemDefinition(problem);
  rrt.setup();
  int evaluations = 0;
  const int max_iterations = options_.max_iterations;
  const ob::PlannerTerminationCondition stop([&evaluations, max_iterations] { return ++evaluations > max_iterations; });
  if (rrt.solve(stop) != ob::PlannerStatus::EXACT_SOLUTION) return {PlanStatus::kNoPathWithinIterations, {}};
  PlanResult result{PlanStatus::kSolved, {}};
  for (const ob::State* state : problem->getSolutionPath()->as<og::PathGeometric>()->getStates()) {
    result.path.push_back(ToJoints(state, dof));
  }
  if (options_.shortcut) result.path = Shortcut(result.path, valid, options_.motion_step);
  return result;
}

bool MotionValid(const JointVector& a, const JointVector& b, const StateValidity& valid, double step) {
  const int n = std::max(1, static_cast<int>(std::ceil((b - a).norm() / step)));
  for (int k = 0; k <= n; ++k) {
    if (!valid(a + (b - a) * (static_cast<double>(k) / n))) return false;
  }
  return true;
}

int FirstInvalidSegment(const JointPath& path, const StateValidity& valid, double step) {
  for (std::size_t i = 0; i + 1 < path.size(); ++i) {
    if (!MotionValid(path[i], path[i + 1], valid, step)) return static_cast<int>(i);
  }
  return -1;
}

JointPath Shortcut(const JointPath& path, const StateValidity& valid, double step) {
  if (path.size() <= 2) return path;
  JointPath out{path.front()};
  std::size_t i = 0;
  while (i + 1 < path.size()) {
    std::size_t j = path.size() - 1;
    while (j > i + 1 && !MotionValid(path[i], path[j], valid, step)) --j;
    out.push_back(path[j]);
    i = j;
  }
  return out;
}

double PathLength(const JointPath& path) {
  double length = 0.0;
  for (std::size_t i = 0; i + 1 < path.size(); ++i) length += (path[i + 1] - path[i]).norm();
  return length;
}

}  // namespace seatwin::manip
