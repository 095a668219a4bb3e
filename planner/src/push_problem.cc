#include "grtc/planner/push_problem.h"

#include <fmt/format.h>

#include <algorithm>
#include <map>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>

#include "grtc/planner/grasp_goal.h"
#include "grtc/planner/physics_goal.h"

namespace grtc::planner {
namespace {

constexpr double kHalfPi = 0.5 * std::numbers::pi;

/// Robot at any of the candidate approaching states.
class ApproachGoal : public PhysicsGoal {
 public:
  ApproachGoal(const ob::SpaceInformationPtr& si, const ob::State* start,
               std::vector<ApproachState> candidates, ApproachTolerance tol)
      : PhysicsGoal(si, start), candidates_(std::move(candidates)), tol_(tol) {}

  double distanceGoal(const ob::State* state) const override {
    const Pose2 g = sim::gripperPoseOf(space_->scene(), PhysicsStateSpace::robotPose(state));
    double best = std::numeric_limits<double>::infinity();
    for (const ApproachState& c : candidates_) best = std::min(best, approachDistance(g, c));
    return best <= tol_.pose_m ? 0.0 : best;
  }

  void sampleGoal(ob::State* state) const override {
    const ApproachState& c = candidates_[rng_.uniformInt(0, static_cast<int>(candidates_.size()) - 1)];
    Pose2 g = c.gripper;
    g.x += rng_.uniformReal(-0.01, 0.01);
    g.y += rng_.uniformReal(-0.01, 0.01);
    g.yaw += rng_.uniformReal(-0.03, 0.03);
    sampleWithBase(state, basePoseFor(space_->scene(), g));
  }

 private:
  std::vector<ApproachState> candidates_;
  ApproachTolerance tol_;
};

/// The pushed object's centre inside the target disc.
class PushGoal : public PhysicsGoal {
 public:
  PushGoal(const ob::SpaceInformationPtr& si, const ob::State* start, int object, double x, double y,
           double radius)
      : PhysicsGoal(si, start), object_(object), x_(x), y_(y), radius_(radius) {}

  double distanceGoal(const ob::State* state) const override {
    const double* p = PhysicsStateSpace::objectPositions(state) + 2 * object_;
    const double d = std::hypot(p[0] - x_, p[1] - y_);
    return d <= radius_ ? 0.0 : d - radius_;
  }

  // Where the robot would be had it carried the object to the target: the
  // start base pose shifted by the object's displacement, with the object there.
  void sampleGoal(ob::State* state) const override {
    const double* p = PhysicsStateSpace::objectPositions(start_) + 2 * object_;
    Pose2 base = PhysicsStateSpace::robotPose(start_);
    base.x += (x_ - p[0]) + rng_.uniformReal(-0.02, 0.02);
    base.y += (y_ - p[1]) + rng_.uniformReal(-0.02, 0.02);
    base.yaw += rng_.uniformReal(-0.05, 0.05);
    sampleWithBase(state, base);
    double* q = state->as<ob::CompoundState>()->as<ob::RealVectorStateSpace::StateType>(1)->values;
    q[2 * object_] = x_;
    q[2 * object_ + 1] = y_;
  }

 private:
  int object_;
  double x_, y_, radius_;
};

/// Is the gripper inside the shelf's reach: between the side walls with room
/// for the fingers, short of the back wall? (A pose beyond a wall clears it,
/// but the robot cannot get there.)
bool withinShelf(const sim::ShelfInterior& shelf, const Pose2& g) {
  constexpr double kFingerSpan = 0.05;
  return g.y - kFingerSpan >= shelf.y_min && g.y + kFingerSpan <= shelf.y_max && g.x + kFingerSpan <= shelf.x_max;
}

/// Is the robot clear of the shelf with the gripper at `gripper`?
bool clearsShelf(sim::World& scratch, const Pose2& gripper, ApproachState& out) {
  out.gripper = gripper;
  out.base = basePoseFor(scratch.scene(), gripper);
  scratch.setRobotPose(out.base);
  return scratch.checkState() != sim::Violation::kRobotTouchesShelf;
}

}  // namespace

double approachDistance(const Pose2& gripper, const ApproachState& c) {
  return std::hypot(gripper.x - c.gripper.x, gripper.y - c.gripper.y) +
         0.5 * std::abs(wrapAngle(gripper.yaw - c.gripper.yaw));
}

std::vector<ApproachState> approachStates(const sim::World& world, int object_index, double target_x,
                                          double target_y, const ApproachParams& params) {
  sim::World scratch(world.scenePtr(), world.limits());
  return approachStates(scratch, world, object_index, target_x, target_y, params);
}

std::vector<ApproachState> approachStates(sim::World& scratch, const sim::World& world, int object_index,
                                          double target_x, double target_y, const ApproachParams& params) {
  if (scratch.scenePtr() != world.scenePtr())
    throw std::invalid_argument("approachStates: the scratch world holds another scene");
  scratch.setLimits(world.limits());
  scratch.restore(world.snapshot());
  const Pose2 o = world.objectPose(object_index);
  const double push_dir = std::atan2(target_y - o.y, target_x - o.x);
  const double push_distance = std::hypot(target_y - o.y, target_x - o.x);

  // Gripper pose for a candidate kind, approach direction `dir` and gripper yaw offset.
  auto candidate = [&](double offset, double dir, double yaw_offset) {
    return Pose2{o.x - offset * std::cos(dir), o.y - offset * std::sin(dir), wrapAngle(dir + yaw_offset)};
  };
  struct Kind {
    ApproachState::Kind kind;
    double offset;
    double yaw_offset;
  };
  const Kind kinds[] = {{ApproachState::Kind::kInHand, params.in_hand_offset_m, 0.0},
                        {ApproachState::Kind::kSide, params.side_offset_m, kHalfPi},
                        {ApproachState::Kind::kSide, params.side_offset_m, -kHalfPi}};
  std::vector<ApproachState> found;
  for (const Kind& k : kinds) {
    // 0, +step, -step, +2 step, ...: the first rotation about the object that clears.
    for (int i = 0; i <= 2 * params.max_rotation_steps; ++i) {
      const double rot = (i % 2 == 1 ? 1 : -1) * ((i + 1) / 2) * params.rotation_step_rad;
      const Pose2 g = candidate(k.offset, push_dir + rot, k.yaw_offset);
      if (std::abs(g.yaw) > params.max_gripper_yaw_rad || !withinShelf(world.scene().shelf(), g)) continue;
      // Pushing along the rotated direction would miss the target by this much.
      if (push_distance * std::abs(std::sin(rot)) > params.max_miss_m) continue;
      ApproachState s;
      s.kind = k.kind;
      s.rotation_rad = rot;
      if (clearsShelf(scratch, g, s)) {
        found.push_back(s);
        break;
      }
    }
  }
  std::stable_sort(found.begin(), found.end(), [](const ApproachState& a, const ApproachState& b) {
    return std::abs(a.rotation_rad) < std::abs(b.rotation_rad);
  });
  return found;
}

std::string whyNoApproach(const sim::World& world, int object_index, double target_x, double target_y,
                          const ApproachParams& params) {
  if (!approachStates(world, object_index, target_x, target_y, params).empty()) return "";
  sim::World scratch(world.scenePtr(), world.limits());
  scratch.restore(world.snapshot());
  const Pose2 o = world.objectPose(object_index);
  const double push_dir = std::atan2(target_y - o.y, target_x - o.x);
  const double push_distance = std::hypot(target_y - o.y, target_x - o.x);
  const sim::ShelfInterior& shelf = world.scene().shelf();
  int total = 0, arm = 0, beyond = 0, miss = 0;
  std::map<std::string, int> touched;  // geom -> poses touching it
  const double offsets[] = {params.in_hand_offset_m, params.side_offset_m, params.side_offset_m};
  const double yaws[] = {0.0, kHalfPi, -kHalfPi};
  for (int k = 0; k < 3; ++k)
    for (int i = 0; i <= 2 * params.max_rotation_steps; ++i) {
      ++total;
      const double rot = (i % 2 == 1 ? 1 : -1) * ((i + 1) / 2) * params.rotation_step_rad;
      const double dir = push_dir + rot;
      const Pose2 g{o.x - offsets[k] * std::cos(dir), o.y - offsets[k] * std::sin(dir), wrapAngle(dir + yaws[k])};
      if (std::abs(g.yaw) > params.max_gripper_yaw_rad) {
        ++arm;
      } else if (!withinShelf(shelf, g)) {
        ++beyond;
      } else if (push_distance * std::abs(std::sin(rot)) > params.max_miss_m) {
        ++miss;
      } else {
        ApproachState s;
        clearsShelf(scratch, g, s);
        for (const std::string& name : scratch.staticGeomsTouched()) ++touched[name];
      }
    }
  std::vector<std::pair<int, std::string>> parts;
  for (const auto& [name, n] : touched) parts.push_back({n, fmt::format("{} touch {}", n, name)});
  if (arm) parts.push_back({arm, fmt::format("{} need the arm turned more than {:.0f} deg", arm,
                                             params.max_gripper_yaw_rad * 180 / std::numbers::pi)});
  if (beyond) parts.push_back({beyond, fmt::format("{} put the gripper beyond a wall", beyond)});
  if (miss) parts.push_back({miss, fmt::format("{} would miss the target by more than {:.2f} m", miss, params.max_miss_m)});
  std::sort(parts.begin(), parts.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
  if (touched.size() == 1 && !arm && !beyond && !miss)
    return fmt::format("every approach pose touches {}", touched.begin()->first);
  std::string out = fmt::format("of {} approach poses:", total);
  for (size_t i = 0; i < parts.size(); ++i) out += (i ? ", " : " ") + parts[i].second;
  return out;
}

GoalSpec approachGoal(const std::vector<ApproachState>& candidates, ApproachTolerance tol) {
  GoalSpec spec{[candidates, tol](const ob::SpaceInformationPtr& si, const ob::State* start) -> ob::GoalPtr {
                  return std::make_shared<ApproachGoal>(si, start, candidates, tol);
                },
                [candidates, tol](const sim::World& w) {
                  const Pose2 g = w.gripperPose();
                  return std::any_of(candidates.begin(), candidates.end(), [&](const ApproachState& c) {
                    return approachDistance(g, c) <= tol.pose_m;
                  });
                },
                {}};
  // Straight to each candidate, and via a point 0.1 m back along the gripper
  // axis (so the fingers arrive head-on rather than sweeping across the object).
  spec.direct_stops_at_goal = false;
  spec.direct_paths = [candidates](const sim::World& w) {
    std::vector<BasePath> paths;
    for (const ApproachState& c : candidates) {  // least rotated first
      const Pose2 back{c.gripper.x - 0.1 * std::cos(c.gripper.yaw), c.gripper.y - 0.1 * std::sin(c.gripper.yaw),
                       c.gripper.yaw};
      paths.push_back({basePoseFor(w.scene(), back), c.base});
      paths.push_back({c.base});
    }
    return paths;
  };
  return spec;
}

GoalSpec pushGoal(int object_index, double x, double y, double radius_m) {
  GoalSpec spec{[=](const ob::SpaceInformationPtr& si, const ob::State* start) -> ob::GoalPtr {
                  return std::make_shared<PushGoal>(si, start, object_index, x, y, radius_m);
                },
                [=](const sim::World& w) {
                  const Pose2 p = w.objectPose(object_index);
                  return std::hypot(p.x - x, p.y - y) <= radius_m;
                },
                {}};
  // Carry the base along the push direction, and along the direction from the
  // gripper to the object (a rotated approaching state pushes that way), far
  // enough to bring the object level with the target plus contact slack; the
  // goal test stops the motion once the object is in its disc.
  spec.direct_paths = [=](const sim::World& w) {
    const Pose2 p = w.objectPose(object_index);
    const Pose2 base = w.robotPose();
    const Pose2 g = w.gripperPose();
    std::vector<BasePath> paths;
    for (double dir : {std::atan2(y - p.y, x - p.x), std::atan2(p.y - g.y, p.x - g.x)}) {
      const double ux = std::cos(dir), uy = std::sin(dir);
      const double along = (x - p.x) * ux + (y - p.y) * uy;
      if (along <= 0) continue;
      for (double slack : {0.1, 0.05})
        paths.push_back({{base.x + (along + slack) * ux, base.y + (along + slack) * uy, base.yaw}});
    }
    return paths;
  };
  return spec;
}

}  // namespace grtc::planner
