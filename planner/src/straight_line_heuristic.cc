#include "grtc/planner/straight_line_heuristic.h"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numbers>
#include <random>
#include <tuple>

#include "grtc/common/errors.h"
#include "grtc/sim/grasp.h"

namespace grtc::planner {
namespace {

uint64_t splitmix64(uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

// Uniform doubles from the raw generator output: std::uniform_real_distribution
// is implementation-defined, this is the same with every standard library.
class Uniform {
 public:
  explicit Uniform(uint64_t seed) : gen_(seed) {}
  double operator()(double lo, double hi) {
    return lo + (hi - lo) * (static_cast<double>(gen_() >> 11) * 0x1.0p-53);
  }

 private:
  std::mt19937_64 gen_;
};

struct Box {
  double x0, x1, y0, y1;
  bool empty() const { return !(x0 <= x1 && y0 <= y1); }
};

struct Disc {
  double x, y, r;
};

struct Candidate {
  double x, y;
  bool near;
};

// Unit vector along the reach line (gripper start to end); its left normal is (-ty, tx).
void lineAxes(const ReachSweep& s, double& tx, double& ty) {
  const double dx = s.end_gripper.x - s.start_gripper.x, dy = s.end_gripper.y - s.start_gripper.y;
  const double len = std::hypot(dx, dy);
  tx = len > 1e-9 ? dx / len : std::cos(s.end_gripper.yaw);
  ty = len > 1e-9 ? dy / len : std::sin(s.end_gripper.yaw);
}

// The base pose whose gripper reference point is `gripper` (inverse of
// sim::gripperPoseOf).
Pose2 basePoseOfGripper(const sim::Scene& scene, const Pose2& gripper) {
  const Pose2& gb = scene.gripperInBase();
  const double base_yaw = wrapAngle(gripper.yaw - gb.yaw);
  const double c = std::cos(base_yaw), sn = std::sin(base_yaw);
  return {gripper.x - (c * gb.x - sn * gb.y), gripper.y - (sn * gb.x + c * gb.y), base_yaw};
}

}  // namespace

StraightLineHeuristic::StraightLineHeuristic(HeuristicConfig config, uint64_t seed)
    : config_(std::move(config)), seed_(seed) {
  const HeuristicConfig& c = config_;
  auto require = [](bool ok, const char* what) {
    if (!ok) throw InputError(fmt::format("heuristic config: {}", what));
  };
  require(c.max_reach_yaw_rad >= 0 && c.max_reach_yaw_rad <= std::numbers::pi,
          "max_reach_yaw_rad must be in [0, pi]");
  require(c.sweep_step_m > 0 && c.sweep_step_rad > 0, "sweep steps must be positive");
  require(c.margin_m >= 0 && c.wall_margin_m >= 0, "margins must not be negative");
  require(c.near_radius_m > 0 && c.min_move_m >= 0, "near_radius_m > 0, min_move_m >= 0");
  require(c.near_draws >= 0 && c.max_draws >= 1, "near_draws >= 0 and max_draws >= 1");
  require(c.candidates >= 1 && c.retries_per_object >= 0, "candidates >= 1, retries >= 0");
  require(c.target_radius_m >= 0, "target_radius_m must not be negative");
  require(c.max_approach_checks >= 1, "max_approach_checks must be at least 1");
  require(c.failed_reach_margin_step_m >= 0, "failed_reach_margin_step_m must not be negative");
  require(c.end_depth_max_shift_m >= 0 && c.end_lateral_max_shift_m >= 0,
          "end pose shifts must not be negative");
  require(c.end_shift_step_m > 0 && c.end_yaw_step_rad > 0, "end pose steps must be positive");
  require(c.remembered_lines >= 0, "remembered_lines must not be negative");
  require(c.predicted_retreat_m >= 0 && c.max_next_line_checks >= 1,
          "predicted_retreat_m >= 0 and max_next_line_checks >= 1");
}

std::string StraightLineHeuristic::name() const {
  return config_.variant == HeuristicVariant::kPaper ? "straight-line-paper"
                                                     : "straight-line-improved";
}

const RobotFootprint& StraightLineHeuristic::footprint(const sim::World& world) const {
  if (footprint_scene_ != world.scenePtr()) {
    footprint_ = robotFootprint(world.scene());
    footprint_scene_ = world.scenePtr();
  }
  return footprint_;
}

sim::World& StraightLineHeuristic::scratch(const sim::World& world) const {
  if (!scratch_ || scratch_->scenePtr() != world.scenePtr())
    scratch_ = std::make_unique<sim::World>(world.scenePtr(), world.limits());
  return *scratch_;
}

ReachSweep StraightLineHeuristic::sweep(const sim::World& world) const {
  const Pose2 g = world.gripperPose();
  const Pose2 goal = world.objectPose(world.scene().goalIndex());
  return sweepWithYaw(world, std::atan2(goal.y - g.y, goal.x - g.x));
}

ReachSweep StraightLineHeuristic::sweepWithYaw(const sim::World& world, double final_yaw) const {
  // The goal centre at the grasp depth straight ahead of the gripper point.
  return sweepWithGrasp(world, final_yaw, sim::graspDepthTarget(world.scene()), 0.0);
}

ReachSweep StraightLineHeuristic::clearSweepWithYaw(const sim::World& world, double final_yaw,
                                                    bool via_front) const {
  const HeuristicConfig& c = config_;
  if (c.variant != HeuristicVariant::kImproved || !c.clear_end_pose)
    return sweepWithGrasp(world, final_yaw, sim::graspDepthTarget(world.scene()), 0.0, via_front);
  const sim::Scene& scene = world.scene();
  const sim::GripperGeometry& gg = scene.gripper();
  const double r = scene.goal().footprint_radius_m;
  const double target = sim::graspDepthTarget(scene);
  // Inside the grasp predicate's window with a millimetre to spare.
  const double depth_max = std::min(target + c.end_depth_max_shift_m, gg.tip_x_m - r - 1e-3);
  const double lateral_max = std::min(c.end_lateral_max_shift_m, gg.inner_half_gap_m - r - 1e-3);
  const double yaw = std::clamp(wrapAngle(final_yaw), -c.max_reach_yaw_rad, c.max_reach_yaw_rad);
  const Pose2 goal = world.objectPose(scene.goalIndex());
  sim::World& w = scratch(world);
  const sim::Snapshot now = world.snapshot();
  // Only the robot against the static shelf counts: contact with objects is
  // allowed (they are what the sweep is for).
  auto clear = [&](double depth, double lateral) {
    const double cy = std::cos(yaw), sy = std::sin(yaw);
    w.restore(now);
    w.setRobotPose(basePoseOfGripper(
        scene, {goal.x - depth * cy + lateral * sy, goal.y - depth * sy - lateral * cy, yaw}));
    const sim::Violation v = w.checkState();
    return v != sim::Violation::kRobotTouchesShelf && v != sim::Violation::kRobotNearShelf;
  };
  // Nominal grasp first; then the goal nearer the fingertips (away from a
  // back wall), each depth with growing sideways shifts (away from a side wall).
  for (double depth = target; depth <= depth_max + 1e-9; depth += c.end_shift_step_m) {
    for (double lateral = 0.0; lateral <= lateral_max + 1e-9; lateral += c.end_shift_step_m) {
      for (double sign : {1.0, -1.0}) {
        if (lateral == 0.0 && sign < 0) continue;
        if (clear(depth, sign * lateral)) return sweepWithGrasp(world, yaw, depth, sign * lateral, via_front);
      }
    }
  }
  ReachSweep s = sweepWithGrasp(world, yaw, target, 0.0, via_front);
  s.end_clear = false;
  return s;
}

ReachSweep StraightLineHeuristic::sweepWithGrasp(const sim::World& world, double final_yaw, double depth,
                                                 double lateral, bool via_front) const {
  const sim::Scene& scene = world.scene();
  const RobotFootprint& fp = footprint(world);
  ReachSweep s;
  s.start_base = world.robotPose();
  s.start_gripper = sim::gripperPoseOf(scene, s.start_base);
  // End: the goal centre at gripper-frame (depth, lateral).
  const double yaw = std::clamp(wrapAngle(final_yaw), -config_.max_reach_yaw_rad,
                                config_.max_reach_yaw_rad);
  const Pose2 goal = world.objectPose(scene.goalIndex());
  s.end_gripper = {goal.x - depth * std::cos(yaw) + lateral * std::sin(yaw),
                   goal.y - depth * std::sin(yaw) - lateral * std::cos(yaw), yaw};
  // Inverse of sim::gripperPoseOf.
  const Pose2& gb = scene.gripperInBase();
  const double base_yaw = wrapAngle(yaw - gb.yaw);
  const double c = std::cos(base_yaw), sn = std::sin(base_yaw);
  s.end_base = {s.end_gripper.x - (c * gb.x - sn * gb.y),
                s.end_gripper.y - (sn * gb.x + c * gb.y), base_yaw};
  std::vector<Pose2> poses;
  if (via_front) {
    // (i) Back straight out to just in front of the shelf, across onto the
    // final grasp's axis, then straight in.
    s.via_front = true;
    const double x_front = scene.shelf().x_min - config_.front_gap_m;
    std::vector<Pose2> corners{s.start_base};
    if (s.start_gripper.x > x_front)
      corners.push_back(basePoseOfGripper(scene, {x_front, s.start_gripper.y, s.start_gripper.yaw}));
    const double cy = std::cos(yaw), sy = std::sin(yaw);
    const double back = std::max(0.0, (s.end_gripper.x - x_front) / cy);
    corners.push_back(basePoseOfGripper(scene, {s.end_gripper.x - back * cy, s.end_gripper.y - back * sy, yaw}));
    corners.push_back(s.end_base);
    for (size_t k = 1; k < corners.size(); ++k) {
      std::vector<Pose2> leg = interpolateStraight(corners[k - 1], corners[k], fp.reach_m,
                                                   config_.sweep_step_m, config_.sweep_step_rad);
      poses.insert(poses.end(), leg.begin() + (poses.empty() ? 0 : 1), leg.end());
    }
  } else {
    poses = interpolateStraight(s.start_base, s.end_base, fp.reach_m, config_.sweep_step_m,
                                config_.sweep_step_rad);
  }
  s.volume = SweptVolume(fp, std::move(poses));

  // Blockers in the order met; at the same pose, the one nearer along the line.
  double tx, ty;
  lineAxes(s, tx, ty);
  std::vector<std::tuple<int, double, int>> met;  // first pose, along-line position, index
  const auto& objects = scene.objects();
  for (int i = 0; i < static_cast<int>(objects.size()); ++i) {
    if (i == scene.goalIndex()) continue;
    const Pose2 p = world.objectPose(i);
    const double r = objects[i].footprint_radius_m + config_.margin_m + extra_margin_m_;
    const int first = s.volume.firstPoseMeeting(p.x, p.y, r);
    if (first >= 0) met.emplace_back(first, tx * p.x + ty * p.y, i);
  }
  std::sort(met.begin(), met.end());
  for (const auto& [first, along, i] : met) {
    s.blockers.push_back(i);
    s.first_pose.push_back(first);
  }
  return s;
}

TargetChoice StraightLineHeuristic::placeTarget(const sim::World& world, const ReachSweep& sweep,
                                                int index, const std::vector<Pose2>& avoid,
                                                uint64_t stream) const {
  const HeuristicConfig& c = config_;
  const bool paper = c.variant == HeuristicVariant::kPaper;
  const sim::Scene& scene = world.scene();
  const auto& objects = scene.objects();
  const double r = objects[index].footprint_radius_m;
  const Pose2 p = world.objectPose(index);
  const sim::ShelfInterior& shelf = scene.shelf();
  const double inset = r + c.wall_margin_m;
  const Box shelf_box{shelf.x_min + inset, shelf.x_max - inset, shelf.y_min + inset,
                      shelf.y_max - inset};
  const Box near_box{std::max(shelf_box.x0, p.x - c.near_radius_m),
                     std::min(shelf_box.x1, p.x + c.near_radius_m),
                     std::max(shelf_box.y0, p.y - c.near_radius_m),
                     std::min(shelf_box.y1, p.y + c.near_radius_m)};
  TargetChoice out;
  if (shelf_box.empty()) return out;

  std::vector<Disc> others;  // every other object, the goal included
  for (int j = 0; j < static_cast<int>(objects.size()); ++j) {
    if (j == index) continue;
    const Pose2 q = world.objectPose(j);
    others.push_back({q.x, q.y, objects[j].footprint_radius_m});
  }
  auto feasible = [&](double x, double y) {
    if (sweep.intersectsDisc(x, y, r + c.margin_m)) return false;
    for (const Disc& o : others)
      if (std::hypot(x - o.x, y - o.y) < r + o.r + c.margin_m) return false;
    for (const Pose2& a : avoid)
      if (std::hypot(x - a.x, y - a.y) < c.target_radius_m) return false;
    return true;
  };
  // The session's own check (GuidedSession: approachStates on the world it
  // passes to next(), so with its ValidityLimits): a target it cannot
  // approach fails there without planning, so it is not a proposal.
  std::vector<ApproachState> states;  // of the last approachable() call
  auto approachable = [&](double x, double y) {
    states.clear();
    if (!c.require_approach_state) return true;
    states = approachStates(scratch(world), world, index, x, y, c.approach);
    if (!states.empty()) return true;
    ++out.filtered;
    return false;
  };
  // (k) Would the object be in a line again after the push? A push succeeds
  // as soon as the object's centre enters the target disc, and a straight
  // push stops there: the object lands target_radius_m short of the target,
  // on the way from where it is. The robot then stands at the approaching
  // state moved by the object's displacement, backed off by the retreat, and
  // the next line runs from there to the same grasp.
  auto inNextLine = [&](double x, double y) {
    const double dx = x - p.x, dy = y - p.y, d = std::hypot(dx, dy);
    const double f = d > c.target_radius_m ? (d - c.target_radius_m) / d : 0.0;
    const double lx = p.x + f * dx, ly = p.y + f * dy;  // where it lands
    if (sweep.intersectsDisc(lx, ly, r + c.margin_m)) return true;  // still in this line
    Pose2 gripper = states.empty() ? Pose2{p.x, p.y, std::atan2(dy, dx)} : states.front().gripper;
    gripper.x += lx - p.x;
    gripper.y += ly - p.y;
    Pose2 base = basePoseOfGripper(scene, gripper);
    base.x -= c.predicted_retreat_m * std::cos(base.yaw);
    base.y -= c.predicted_retreat_m * std::sin(base.yaw);
    const RobotFootprint& fp = footprint(world);
    const SweptVolume next_line(fp, interpolateStraight(base, sweep.end_base, fp.reach_m, c.sweep_step_m,
                                                        c.sweep_step_rad));
    return next_line.intersectsDisc(lx, ly, r + c.margin_m);
  };

  const uint64_t stream_key = stream * 0x10001ull + static_cast<uint64_t>(index);
  Uniform uniform(splitmix64(seed_ ^ splitmix64(stream_key)));
  // kImproved: scores a batch of candidates and checks them best first
  // (the approach filter); true when one passed (then in `out`).
  auto rankAndCheck = [&](const std::vector<Candidate>& candidates) -> bool {
    // kImproved: score the candidates. The side of the reach line that holds
    // more of them has more free space there (draws are uniform over the region).
    double tx, ty;
    lineAxes(sweep, tx, ty);
    auto side = [&](double x, double y) {
      return (-ty * (x - sweep.start_gripper.x) + tx * (y - sweep.start_gripper.y)) >= 0 ? 1 : -1;
    };
    int balance = 0;
    for (const Candidate& k : candidates) balance += side(k.x, k.y);
    const int free_side = balance >= 0 ? 1 : -1;
    const TargetScoreWeights& w = c.weights;
    std::vector<std::pair<double, int>> ranked;  // (score, candidate index)
    ranked.reserve(candidates.size());
    for (const Candidate& k : candidates) {
      const double ux = k.x - p.x, uy = k.y - p.y, dist = std::hypot(ux, uy);
      const double along = (tx * ux + ty * uy) / dist, across = std::abs(-ty * ux + tx * uy) / dist;
      // Clearance to the sweep counts up to the success disc's radius: only then
      // does any successful push leave the object outside the swept volume.
      const double sweep_gap = std::min(sweep.volume.distanceTo(k.x, k.y) - r, c.target_radius_m);
      double object_gap = w.clearance_cap_m;
      for (const Disc& o : others)
        object_gap = std::min(object_gap, std::hypot(k.x - o.x, k.y - o.y) - r - o.r);
      const double wall_gap = std::min({w.clearance_cap_m, k.x - r - shelf.x_min,
                                        shelf.x_max - k.x - r, k.y - r - shelf.y_min,
                                        shelf.y_max - k.y - r});
      // (j) Out of the lines of earlier decisions, where possible.
      int remembered_hits = 0;
      for (const ReachSweep* line : remembered_)
        remembered_hits += line->intersectsDisc(k.x, k.y, r + c.margin_m);
      const double score = -w.remembered_line * remembered_hits +
                           w.sweep_clearance * sweep_gap + w.object_clearance * object_gap +
                           w.wall_clearance * wall_gap - w.distance * dist + w.sideways * across -
                           w.backwards * std::max(0.0, -along) +
                           (side(k.x, k.y) == free_side ? w.free_side : 0.0);
      ranked.emplace_back(score, static_cast<int>(ranked.size()));
    }
    // Best first; equal scores in draw order. Only the approach check costs
    // (one scratch world, a few mj_forward): candidates are checked in this
    // order until one passes, usually the first.
    std::stable_sort(ranked.begin(), ranked.end(),
                     [](const auto& a, const auto& b) { return a.first > b.first; });
    std::optional<Candidate> in_the_way;  // (k) the best approachable one that would be in the next line
    for (const auto& [score, i] : ranked) {
      const Candidate& k = candidates[i];
      if (!approachable(k.x, k.y)) {
        if (out.filtered >= c.max_approach_checks) break;
        continue;
      }
      if (c.predict_next_line && inNextLine(k.x, k.y)) {
        ++out.in_next_line;
        if (!in_the_way) in_the_way = k;
        if (out.in_next_line < c.max_next_line_checks) continue;
        break;
      }
      in_the_way.reset();
      out.found = true;
      out.x = k.x;
      out.y = k.y;
      out.near_regime = k.near;
      return true;
    }
    if (in_the_way) {  // every one checked would be in the way again: the best of them
      out.found = true;
      out.x = in_the_way->x;
      out.y = in_the_way->y;
      out.near_regime = in_the_way->near;
      return true;
    }
    return false;
  };

  std::vector<Candidate> candidates;
  int draw = 0;
  // (h) After a batch whose every candidate lacked an approaching state, the
  // next batch may also come from the whole shelf.
  bool later_batch = false;
  for (;;) {
    candidates.clear();
    while (draw < c.max_draws) {
      ++draw;
      const bool near = draw <= c.near_draws && !near_box.empty();
      // kImproved: the near region's candidates, when there are any, are enough.
      if (!paper && !near && !candidates.empty() && !later_batch) break;
      const Box& b = near ? near_box : shelf_box;
      const double x = uniform(b.x0, b.x1), y = uniform(b.y0, b.y1);
      out.draws = draw;
      const double moved = std::hypot(x - p.x, y - p.y);
      if (near && moved < c.min_move_m) continue;
      // kImproved: a target whose success disc already holds the object is a no-op push.
      if (!paper && moved < c.target_radius_m) continue;
      if (!feasible(x, y)) continue;
      ++out.feasible;
      if (paper) {  // the paper takes the first feasible draw (that can be approached)
        if (!approachable(x, y)) {
          if (out.filtered >= c.max_approach_checks) return out;
          continue;
        }
        out.found = true;
        out.x = x;
        out.y = y;
        out.near_regime = near;
        return out;
      }
      candidates.push_back({x, y, near});
      if (static_cast<int>(candidates.size()) >= c.candidates) break;
    }
    if (candidates.empty() || rankAndCheck(candidates)) return out;
    if (!c.more_candidates_when_filtered || out.filtered >= c.max_approach_checks || draw >= c.max_draws)
      return out;
    later_batch = true;
  }
}

std::optional<HighLevelAction> StraightLineHeuristic::next(
    const sim::World& current, const std::vector<ActionOutcome>& history) {
  decision_ = {};
  // The history length picks the random stream: a repeated call on the same
  // state and history gives the same action, a call after a failure another.
  const uint64_t stream = history.size();
  std::optional<HighLevelAction> a = config_.variant == HeuristicVariant::kPaper
                                         ? nextPaper(current, stream)
                                         : nextImproved(current, history, stream);
  filtered_total_ += decision_.filtered;
  return a;
}

namespace {

// Why an object got no target: nothing feasible at all, or feasible targets
// that could not be approached.
std::string noTargetReason(const std::string& name, const TargetChoice& t) {
  if (t.filtered == 0)
    return fmt::format("no free target for {} outside the swept volume after {} draws", name, t.draws);
  return fmt::format("no target for {} with an approach state: {} without one skipped after {} draws",
                     name, t.filtered, t.draws);
}

std::string filteredNote(int filtered) {
  if (filtered == 0) return "";
  return fmt::format("; {} target{} without an approach state skipped", filtered,
                     filtered == 1 ? "" : "s");
}

}  // namespace

std::optional<HighLevelAction> StraightLineHeuristic::push(const sim::World& world, int index,
                                                           const TargetChoice& t,
                                                           const std::string& note) {
  const auto& o = world.scene().objects()[index];
  decision_.object = index;
  decision_.target = t;
  // Every object the straight reach meets, in the order met: what an operator
  // reads as "why this push" ("obj_4 and obj_9 block the straight reach").
  std::vector<std::string> names;
  for (int b : decision_.sweep.blockers) names.push_back(world.scene().objects()[b].name);
  if (std::find(names.begin(), names.end(), o.name) == names.end()) names.insert(names.begin(), o.name);
  const std::string blockers = names.size() == 1 ? names[0]
                               : fmt::format("{} and {}", fmt::join(names.begin(), names.end() - 1, ", "), names.back());
  decision_.reason = fmt::format("{} {} the straight reach; {} first: push to ({:.3f}, {:.3f}) after {} draws{}{}",
                                 blockers, names.size() == 1 ? "blocks" : "block", o.name, t.x, t.y, t.draws,
                                 filteredNote(decision_.filtered), note);
  return HighLevelAction::push(o.name, t.x, t.y);
}

std::optional<HighLevelAction> StraightLineHeuristic::nextPaper(const sim::World& world,
                                                                uint64_t stream) {
  decision_.sweep = sweep(world);
  const ReachSweep& s = decision_.sweep;
  if (s.blockers.empty()) {
    decision_.reason = "nothing meets the straight reach: reach";
    return HighLevelAction::reach();
  }
  const int index = s.blockers.front();
  const TargetChoice t = placeTarget(world, s, index, {}, stream);
  decision_.filtered += t.filtered;
  if (!t.found) {
    decision_.object = index;
    decision_.target = t;
    decision_.reason = noTargetReason(world.scene().objects()[index].name, t);
    return std::nullopt;
  }
  return push(world, index, t, "");
}

std::optional<HighLevelAction> StraightLineHeuristic::nextImproved(
    const sim::World& world, const std::vector<ActionOutcome>& history, uint64_t stream) {
  const HeuristicConfig& c = config_;
  const sim::Scene& scene = world.scene();
  // (e) Reaches that failed since the last successful push widen the sweep.
  int failed_reaches = 0;
  for (auto it = history.rbegin(); it != history.rend() && !it->success; ++it)
    failed_reaches += it->action.isReach();
  extra_margin_m_ = c.failed_reach_margin_step_m * std::min(failed_reaches, 3);
  struct ResetMargin {
    double& m;
    ~ResetMargin() { m = 0.0; }
  } reset{extra_margin_m_};
  struct ForgetLines {
    std::vector<const ReachSweep*>& lines;
    ~ForgetLines() { lines.clear(); }
  } forget{remembered_};  // placeTarget() called on its own keeps no memory
  // (d) Among the direct line and lines with other final yaws, the one meeting
  // the fewest objects; ties keep the direct line (the paper's).
  const Pose2 g = world.gripperPose();
  const Pose2 goal = world.objectPose(scene.goalIndex());
  const double direct_yaw =
      std::clamp(std::atan2(goal.y - g.y, goal.x - g.x), -c.max_reach_yaw_rad, c.max_reach_yaw_rad);
  ReachSweep best = clearSweepWithYaw(world, direct_yaw);
  std::string line_note;
  if (!best.end_clear) {
    // (g) No grasp at the direct yaw clears the shelf (a finger in a wall):
    // the clear line meeting the fewest objects, nearest the direct yaw.
    std::vector<double> yaws{0.0};
    const int steps = static_cast<int>(std::floor(c.max_reach_yaw_rad / c.end_yaw_step_rad + 1e-9));
    for (int k = -steps; k <= steps; ++k)
      if (k != 0) yaws.push_back(k * c.end_yaw_step_rad);
    std::optional<ReachSweep> chosen;
    for (double yaw : yaws) {
      ReachSweep other = clearSweepWithYaw(world, yaw);
      if (!other.end_clear) continue;
      if (!chosen || other.blockers.size() < chosen->blockers.size() ||
          (other.blockers.size() == chosen->blockers.size() &&
           std::abs(yaw - direct_yaw) < std::abs(chosen->end_gripper.yaw - direct_yaw)))
        chosen = std::move(other);
    }
    if (chosen) {
      line_note = fmt::format(" (direct yaw {:.2f} puts the gripper into the shelf)", direct_yaw);
      best = std::move(*chosen);
    }
  } else {
    for (double offset : c.alternative_yaw_offsets_rad) {
      if (best.blockers.empty()) break;
      const double yaw =
          std::clamp(direct_yaw + offset, -c.max_reach_yaw_rad, c.max_reach_yaw_rad);
      if (std::abs(yaw - direct_yaw) < 1e-9) continue;
      ReachSweep other = clearSweepWithYaw(world, yaw);
      if (other.end_clear && other.blockers.size() < best.blockers.size()) best = std::move(other);
    }
  }
  // The line (i) replaced and its note: tried when no blocker of the line via
  // the front can be moved (bench/scene_02: the line via the front met one
  // object fewer, none of them movable, where the direct line's first blocker was).
  std::optional<std::pair<ReachSweep, std::string>> replaced;
  if (c.via_front_lines && !best.blockers.empty()) {
    // (i) The same grasps reached via the front of the shelf: used when one
    // meets strictly fewer objects (ties: the yaw nearest the direct one).
    std::vector<double> yaws{direct_yaw};
    if (!line_note.empty() || !clearSweepWithYaw(world, direct_yaw).end_clear) {
      yaws = {0.0};
      const int steps = static_cast<int>(std::floor(c.max_reach_yaw_rad / c.end_yaw_step_rad + 1e-9));
      for (int k = -steps; k <= steps; ++k)
        if (k != 0) yaws.push_back(k * c.end_yaw_step_rad);
    } else {
      for (double offset : c.alternative_yaw_offsets_rad)
        yaws.push_back(std::clamp(direct_yaw + offset, -c.max_reach_yaw_rad, c.max_reach_yaw_rad));
    }
    std::optional<ReachSweep> chosen;
    for (double yaw : yaws) {
      ReachSweep other = clearSweepWithYaw(world, yaw, true);
      if (!other.end_clear && best.end_clear) continue;
      if (!chosen || other.blockers.size() < chosen->blockers.size() ||
          (other.blockers.size() == chosen->blockers.size() &&
           std::abs(other.end_gripper.yaw - direct_yaw) < std::abs(chosen->end_gripper.yaw - direct_yaw)))
        chosen = std::move(other);
    }
    if (chosen && chosen->blockers.size() < best.blockers.size()) {
      replaced.emplace(best, line_note);
      line_note += fmt::format(" (via the front of the shelf, final yaw {:.2f}: {} objects in the way, not {})",
                               chosen->end_gripper.yaw, chosen->blockers.size(), best.blockers.size());
      best = std::move(*chosen);
    }
  }
  decision_.sweep = std::move(best);
  const ReachSweep& s = decision_.sweep;
  // (j) The lines of the earlier calls (shorter histories) are remembered;
  // a call on a history seen before replaces what that call remembered.
  remembered_.clear();
  if (c.remembered_lines > 0) {
    while (!lines_.empty() && lines_.back().first >= history.size()) lines_.pop_back();
    const size_t n = lines_.size(), keep = static_cast<size_t>(c.remembered_lines);
    for (size_t i = n > keep ? n - keep : 0; i < n; ++i) remembered_.push_back(&lines_[i].second);
    lines_.emplace_back(history.size(), s);
  }
  if (s.blockers.empty()) {
    decision_.reason = fmt::format("nothing meets the straight reach (final yaw {:.2f}{}{}): reach",
                                   s.end_gripper.yaw, line_note,
                                   failed_reaches ? fmt::format(", sweep widened by {:.2f} m after {} failed reaches",
                                                                extra_margin_m_, failed_reaches)
                                                  : "");
    return HighLevelAction::reach();
  }

  // Failed targets per object since the last successful action (a success
  // changed the state, so earlier failures say little about the new one).
  std::map<int, std::vector<Pose2>> failed;
  for (auto it = history.rbegin(); it != history.rend() && !it->success; ++it) {
    const int i = it->action.isReach() ? -1 : scene.objectIndex(it->action.object);
    if (i >= 0) failed[i].push_back({it->action.x, it->action.y, 0.0});
  }

  std::vector<std::string> passed_over;
  for (;;) {
    if (std::optional<HighLevelAction> a = pushABlocker(world, decision_.sweep, failed, line_note, stream, passed_over))
      return a;
    if (!replaced) break;
    // Line (i) had no movable blocker: the line it replaced, remembered instead.
    passed_over.push_back("no blocker of the line via the front can be moved");
    decision_.sweep = std::move(replaced->first);
    line_note = std::move(replaced->second);
    replaced.reset();
    if (c.remembered_lines > 0) lines_.back().second = decision_.sweep;
    if (decision_.sweep.blockers.empty()) {
      decision_.reason = fmt::format("{}; nothing meets the straight reach (final yaw {:.2f}{}): reach",
                                     fmt::join(passed_over, "; "), decision_.sweep.end_gripper.yaw, line_note);
      return HighLevelAction::reach();
    }
  }
  decision_.reason = fmt::format("{}", fmt::join(passed_over, "; "));
  if (c.reach_when_exhausted) {
    // The reach planner may still push past the clutter (robot-object contact
    // is allowed); better than ending the session without trying.
    decision_.reason += "; no blocker can be moved: reach anyway";
    return HighLevelAction::reach();
  }
  return std::nullopt;
}

std::optional<HighLevelAction> StraightLineHeuristic::pushABlocker(const sim::World& world, const ReachSweep& s,
                                                                   std::map<int, std::vector<Pose2>>& failed,
                                                                   const std::string& line_note, uint64_t stream,
                                                                   std::vector<std::string>& passed_over) {
  const HeuristicConfig& c = config_;
  const sim::Scene& scene = world.scene();
  for (int index : s.blockers) {
    const std::string& name = scene.objects()[index].name;
    const std::vector<Pose2>& avoid = failed[index];
    // (b) An object is retried with a target away from its failed ones, up
    // to retries_per_object times; then (c) the next blocker along the sweep.
    if (static_cast<int>(avoid.size()) > c.retries_per_object) {
      passed_over.push_back(fmt::format("{} failed {} times", name, avoid.size()));
    } else {
      const TargetChoice t = placeTarget(world, s, index, avoid, stream);
      decision_.filtered += t.filtered;
      if (t.found) {
        std::string note;
        if (!avoid.empty())
          note = fmt::format(" (retry {} of {})", avoid.size(), c.retries_per_object);
        if (!passed_over.empty())
          note += fmt::format("; passed over: {}", fmt::join(passed_over, "; "));
        return push(world, index, t, line_note + note);
      }
      decision_.object = index;
      decision_.target = t;
      passed_over.push_back(noTargetReason(name, t));
    }
    if (!c.try_next_blocker) break;
  }
  return std::nullopt;
}

}  // namespace grtc::planner
