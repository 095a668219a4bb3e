// The two planning problems of a push action (paper, Section IV-A): reach an
// approaching state near the object, then push it into its target disc.
#pragma once

#include <vector>

#include "grtc/planner/rtc_planner.h"

namespace grtc::planner {

/// A candidate approaching state: where the gripper reference point should be.
struct ApproachState {
  enum class Kind { kInHand, kSide } kind = Kind::kInHand;  ///< q_a1, q_a2
  Pose2 gripper;  ///< world frame
  Pose2 base;     ///< the robot base pose that puts the gripper there
  double rotation_rad = 0.0;  ///< how far it was rotated about the object to clear the shelf
};

struct ApproachParams {
  double in_hand_offset_m = 0.055;  ///< q_a1: gripper point behind the object along -u, facing u
  double side_offset_m = 0.12;      ///< q_a2: behind the object, turned 90 deg (finger side faces it)
  double rotation_step_rad = 0.1745;  ///< 10 deg, as the original
  int max_rotation_steps = 6;         ///< up to +-60 deg
  double max_gripper_yaw_rad = 1.2;   ///< the arm enters through the open front of the shelf
  /// A rotation that would make the push miss the target centre by more than
  /// this (push distance x sin(rotation)) is not worth approaching.
  double max_miss_m = 0.08;
};

/// q_a1 and q_a2 for pushing object `object_index` of `world` towards
/// (target_x, target_y); a candidate that puts the robot against the shelf is
/// rotated about the object in steps, both ways, until it clears. Empty when
/// none clears. Least rotated first. Uses a scratch copy: `world` is not changed.
std::vector<ApproachState> approachStates(const sim::World& world, int object_index,
                                          double target_x, double target_y,
                                          const ApproachParams& params = {});
/// The same, checking candidates in `scratch` (a world of the same scene,
/// given world's limits and state here) instead of a new one: for callers that
/// check many targets (the straight-line heuristic). Same result.
std::vector<ApproachState> approachStates(sim::World& scratch, const sim::World& world,
                                          int object_index, double target_x, double target_y,
                                          const ApproachParams& params = {});

/// Why approachStates() finds no approaching state for this push, in words an
/// operator can act on: "every approach pose touches wall_left", or a tally
/// ("of 39 approach poses: 20 touch wall_back, 12 need the arm turned more
/// than 69 deg, 7 would miss the target by more than 0.08 m"). "" when there
/// is one. Same candidates and checks as approachStates().
std::string whyNoApproach(const sim::World& world, int object_index, double target_x, double target_y,
                          const ApproachParams& params = {});

/// Tolerance of the approach goal, measured at the gripper (facts.md: 0.06 on
/// the pose): |position error| + 0.5 |yaw error| <= tolerance (OMPL's SE(2)
/// weighting), so a yaw error counts where it moves the fingers.
struct ApproachTolerance {
  double pose_m = 0.06;
};

/// Goal: the robot at any of the candidate approaching states (one multi-goal problem).
GoalSpec approachGoal(const std::vector<ApproachState>& candidates, ApproachTolerance tol = {});

/// Goal: the object's centre inside the disc of `radius_m` around the target.
GoalSpec pushGoal(int object_index, double target_x, double target_y, double radius_m);

/// Gripper-pose distance used by the approach goal.
double approachDistance(const Pose2& gripper, const ApproachState& candidate);

}  // namespace grtc::planner
