// One simulated world: an mjData over a shared Scene, owned by one thread.
//
// Everything that advances physics goes through applyTwist(), which checks the
// validity rules at every physics step. Snapshots capture the complete
// integration state (including the solver warm start), so restore + re-run is
// bit-exact.
#pragma once

#include <mujoco/mujoco.h>

#include <functional>
#include <memory>
#include <string_view>
#include <vector>

#include "grtc/common/angles.h"
#include "grtc/common/motion.h"
#include "grtc/sim/grasp.h"
#include "grtc/sim/scene.h"

namespace grtc::sim {

using grtc::Twist;  ///< a world-frame base twist (common/motion.h)

/// Why a state is invalid. Names are stable: results and logs report them.
enum class Violation {
  kNone,
  kRobotTouchesShelf,  ///< a robot geom touches a static obstacle
  kObjectLeftShelf,    ///< an object's footprint left the shelf interior
  kObjectTipped,       ///< an object tilted more than the tip limit
  kPhysicsUnstable,    ///< MuJoCo reported bad accelerations or non-finite state
  /// A robot box closer to a static box than ValidityLimits::shelf_clearance_m
  /// (only when that is set: plans for a robot keep a margin to the walls).
  kRobotNearShelf,
};
std::string_view violationName(Violation v);

struct ValidityLimits {
  double tip_limit_rad = 0.1;       ///< facts.md: roll or pitch > 0.1 rad
  /// Contact penetration allowed against walls: objects pressed into a wall by
  /// others sink 2-3 mm into it (soft contacts) without leaving; walls stop
  /// them anyway, so this matters at the open front.
  double shelf_tolerance_m = 5e-3;
  /// When > 0, robot boxes must stay this far from the static boxes (the
  /// walls) at every step: a plan executed by a robot whose pose is known
  /// only to a few mm must not graze the shelf. 0 (default): touching counts.
  double shelf_clearance_m = 0.0;
};

struct RolloutResult {
  Violation violation = Violation::kNone;
  int steps = 0;          ///< physics steps taken (stops at the first violation)
  bool stopped = false;   ///< the stop test held after `steps` steps
  bool valid() const { return violation == Violation::kNone; }
};

using Snapshot = std::vector<mjtNum>;

class World {
 public:
  explicit World(std::shared_ptr<const Scene> scene, ValidityLimits limits = {});
  ~World();
  World(const World&) = delete;
  World& operator=(const World&) = delete;

  const Scene& scene() const { return *scene_; }
  const std::shared_ptr<const Scene>& scenePtr() const { return scene_; }
  const mjModel* model() const { return scene_->model(); }
  mjData* data() { return data_; }
  const mjData* data() const { return data_; }

  /// Back to the scene's start state.
  void reset();

  // Snapshot: time, qpos, qvel, act, qacc_warmstart, ctrl (Scene::snapshotSize()).
  void saveSnapshot(mjtNum* out) const;
  void restoreSnapshot(const mjtNum* in);
  Snapshot snapshot() const;
  void restore(const Snapshot& s) { restoreSnapshot(s.data()); }

  /// Holds the twist for `duration_s` (rounded to whole physics steps),
  /// checking validity after every step; stops at the first violation.
  RolloutResult applyTwist(const Twist& twist, double duration_s);
  /// Same, but also stops as soon as `stop` holds after a (valid) step: the
  /// planner tests its goal at every physics step, not only at segment ends.
  RolloutResult applyTwistUntil(const Twist& twist, double duration_s,
                                const std::function<bool(const World&)>& stop);
  /// One physics step with the current control; returns the violation, if any.
  /// Robot-shelf contact is seen one step late (contacts are found at the start
  /// of a step); applyTwist* checks the final state itself.
  Violation step();
  /// Checks the current state without stepping (positions, tilt, contacts).
  Violation checkState();
  /// After checkState(): the names of the static geoms (walls, shelf
  /// board) the robot touches, each once ("wall_left"); unnamed ones as "shelf".
  std::vector<std::string> staticGeomsTouched() const;

  /// Puts the base at `base` with zero velocity (no physics step); for
  /// geometric checks of candidate poses, not for motion.
  void setRobotPose(const Pose2& base);
  Pose2 robotPose() const;
  Pose2 gripperPose() const;
  Pose2 objectPose(int index) const;
  /// Tilt of an object's z axis from vertical, radians.
  double objectTilt(int index) const;
  GraspStatus graspStatus(const GraspTolerance& tol = {}) const;
  bool goalReached() const { return graspStatus().reached(); }

  const ValidityLimits& limits() const { return limits_; }
  /// Different rules from now on (the coordinator's verifier checks plans of
  /// subproblems with different margins in one world).
  void setLimits(const ValidityLimits& limits) { limits_ = limits; }
  /// Physics steps taken since construction (for throughput figures).
  long long stepCount() const { return step_count_; }

 private:
  Violation checkPositions() const;
  Violation checkContacts() const;
  Violation checkClearance() const;
  void setTwist(const Twist& t);

  std::shared_ptr<const Scene> scene_;
  mjData* data_ = nullptr;
  ValidityLimits limits_;
  long long step_count_ = 0;
  std::vector<int> robot_boxes_, static_boxes_;  ///< geom ids the clearance rule compares
  std::vector<mjtNum> warmstart_scratch_;  ///< checkState() keeps the warm start here
  int bad_qacc_warnings_ = 0;
};

}  // namespace grtc::sim
