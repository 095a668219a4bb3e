// High-level actions and where they come from (paper, Section IV).
//
// An action is "push object o_i into the disc around (x_i, y_i)" or "reach the
// goal". Sources (the straight-line heuristic, a scripted file, later the
// operator console) all answer one question: the next action, given the
// current state and what happened to the previous ones.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "grtc/sim/world.h"

namespace grtc::planner {

struct HighLevelAction {
  enum class Kind { kPush, kReach };
  Kind kind = Kind::kReach;
  std::string object;    ///< kPush: the object to move (scene body name)
  double x = 0, y = 0;   ///< kPush: target disc centre, world frame, metres
  /// kPush: the target disc's radius, m (kMinTargetRadiusM..kMaxTargetRadiusM);
  /// none: the session's (GuidedConfig::target_diameter_m / 2).
  std::optional<double> target_radius_m;

  static HighLevelAction push(std::string object, double x, double y,
                              std::optional<double> target_radius_m = std::nullopt) {
    return {Kind::kPush, std::move(object), x, y, target_radius_m};
  }
  static HighLevelAction reach() { return {}; }
  bool isReach() const { return kind == Kind::kReach; }
};

/// "push obj_3 to (1.500, 0.120)", with "within 0.150 m" when the action
/// has its own radius, or "reach the goal".
std::string describe(const HighLevelAction& action);

/// Throws InputError naming the problem: an unknown object, the goal object as
/// a push target, a target that is not finite or whose disc centre would put
/// the object outside the shelf interior, a radius outside
/// kMinTargetRadiusM..kMaxTargetRadiusM.
void validateAction(const sim::Scene& scene, const HighLevelAction& action);

/// What became of one proposed action.
struct ActionOutcome {
  HighLevelAction action;
  bool success = false;
  std::string failed_phase;  ///< "rejected", "approach", "push" or "" on success
  std::string reason;        ///< e.g. "timeout", "verify:object_left_shelf", a rejection message
};

class ActionSource {
 public:
  virtual ~ActionSource() = default;
  /// The next action for `current`, or nullopt when the source has nothing
  /// more to propose (the session then ends without reaching).
  virtual std::optional<HighLevelAction> next(const sim::World& current,
                                              const std::vector<ActionOutcome>& history) = 0;
  virtual std::string name() const = 0;
  /// Proposals the source considered and dropped as infeasible before
  /// proposing (the heuristic's approach-state filter); 0 for sources that
  /// propose as they are told.
  virtual long long filteredProposals() const { return 0; }
  /// Why the last next() returned what it did, in one line ("" when the
  /// source does not say: a recording, an operator).
  virtual std::string lastReason() const { return {}; }
  /// Whether a failed reach (in the history as a reach outcome with
  /// failed_phase "reach") makes the source propose something else. The
  /// session then gives a reach a bounded attempt (GuidedConfig::reach_attempt_s)
  /// instead of all the time left.
  virtual bool reconsidersFailedReach() const { return false; }
};

}  // namespace grtc::planner
