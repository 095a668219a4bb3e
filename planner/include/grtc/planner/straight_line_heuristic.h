// GRTC-Heuristic (paper, Section IV-D, Algorithm 2): the robot imagines
// driving in a straight line from its current pose to a pose grasping the
// goal; the first object its swept volume meets is pushed to a free target
// outside that volume; with nothing in the way, the action is "reach".
//
// Two variants, selectable so that they can be compared (docs/heuristic.md):
// - kPaper: the paper's rule. The first blocker; a target drawn within
//   +-0.3 m of it, at least 0.2 m away, collision-free and clear of the swept
//   volume, falling back to the whole shelf after 200 draws. Memoryless.
// - kImproved: scores feasible targets instead of taking the first, retries a
//   failed object with a different target, moves on to the next blocker when
//   one cannot be placed or failed too often, and may pick a reach line with
//   a different final yaw that meets fewer objects.
//
// Pure geometry (robot_footprint.h), no physics rollouts: the original re-ran
// a 3 s rollout per candidate target and had no time-out (facts.md). Every
// search here is bounded by `max_draws`; "no target" is a result (nullopt and
// lastReason()), not an exception. A target is proposed only if the session
// could approach it: approachStates() (push_problem.h), the session's own
// check, must find an approaching state; targets without one are skipped and
// counted (filteredProposals()). Deterministic: next() is a function of the
// seed, the world state and the history (its length picks the random stream).
// One instance serves one session (it caches the footprint; not thread-safe).
#pragma once

#include <cstdint>
#include <deque>
#include <memory>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "grtc/planner/actions.h"
#include "grtc/planner/push_problem.h"
#include "grtc/planner/robot_footprint.h"

namespace grtc::planner {

enum class HeuristicVariant { kPaper, kImproved };

/// Weights of the improved variant's target score (higher is better). Terms
/// are in metres (clearances, distance) or unitless fractions.
struct TargetScoreWeights {
  double sweep_clearance = 1.0;   ///< per metre of clearance to the swept volume (capped)
  double object_clearance = 0.5;  ///< per metre of gap to the nearest other object (capped)
  double wall_clearance = 0.5;    ///< per metre of gap to the nearest wall (capped)
  double clearance_cap_m = 0.05;  ///< cap of the object and wall clearances
  double distance = 0.2;          ///< penalty per metre the object must travel
  double sideways = 0.05;         ///< for a push across the reach line (|sin| of the angle)
  double backwards = 0.1;         ///< penalty for a push towards the robot (cos < 0)
  double free_side = 0.03;        ///< bonus for the side of the line with more free space
  /// Penalty per remembered reach line (HeuristicConfig::remembered_lines,
  /// rule j) the target disc meets: larger than the other terms together, so
  /// a candidate clear of them wins whenever there is one.
  double remembered_line = 1.0;
};

struct HeuristicConfig {
  HeuristicVariant variant = HeuristicVariant::kImproved;
  // Reach line and sweep.
  double max_reach_yaw_rad = 0.5;  ///< final gripper yaw clamped to +-this (world)
  double sweep_step_m = 0.005;     ///< max footprint point motion between sweep poses
  double sweep_step_rad = 0.01;    ///< max yaw change between sweep poses
  double margin_m = 0.005;         ///< added to object radii against the sweep and each other
  // Target sampling (paper numbers, facts.md).
  double near_radius_m = 0.3;  ///< first draws within +-this of the object (x and y)
  double min_move_m = 0.2;     ///< ... and at least this far from it
  int near_draws = 200;        ///< then the whole shelf
  int max_draws = 2000;        ///< per object, then give up
  double wall_margin_m = 0.01;  ///< target disc (object radius) kept this far from walls
  // Approach filter (both variants): a target is proposed only when
  // approachStates(world, object, x, y, approach) is non-empty, on the world
  // next() gets. A GuidedSession passes its own world, which carries the
  // session's ValidityLimits (shelf_clearance_m), and calls approachStates
  // with default ApproachParams: keep `approach` equal to the session's.
  bool require_approach_state = true;
  ApproachParams approach;       ///< as the session's approachStates() call
  int max_approach_checks = 300;  ///< per object search: failed checks before giving up on it (100 until run E)
  // Improved variant only.
  int candidates = 40;            ///< feasible draws scored per target
  double target_radius_m = 0.1;   ///< the session's success disc (d / 2)
  int retries_per_object = 2;     ///< extra proposals for an object after failures
  /// After each failed reach since the last successful push, objects this
  /// much nearer the swept volume count as blockers too (capped at 3 steps):
  /// a reach that failed says the straight-line model was too optimistic.
  double failed_reach_margin_step_m = 0.02;
  bool try_next_blocker = true;   ///< next blocker along the sweep when one cannot be moved
  std::vector<double> alternative_yaw_offsets_rad{-0.25, 0.25};  ///< other reach lines
  bool reach_when_exhausted = true;  ///< "reach" when no blocker can be proposed any more
  /// (g) The reach line ends in a grasp whose robot pose clears the shelf:
  /// when the nominal grasp (goal at sim::graspDepthTarget, centred) would
  /// put a finger into a wall (goals near the back or a side wall), the
  /// goal is moved within the grasp window, up to `end_depth_max_shift_m`
  /// towards the fingertips and `end_lateral_max_shift_m` sideways, in
  /// `end_shift_step_m` steps; a final yaw with no clear grasp at all is
  /// replaced by the clear one, every `end_yaw_step_rad` over +-max_reach_yaw_rad
  /// (and 0), meeting the fewest objects (ties: nearest the direct yaw).
  bool clear_end_pose = true;
  double end_depth_max_shift_m = 0.03;
  double end_lateral_max_shift_m = 0.008;
  double end_shift_step_m = 0.003;
  double end_yaw_step_rad = 0.05;
  /// (h) When every scored candidate of a blocker lacks an approaching state,
  /// draw another batch (whole shelf after near_draws) while max_approach_checks
  /// and max_draws allow, instead of giving up on the object after one batch.
  /// On since run E (BENCHMARKS.md): on bench_real/scene_09's wall-hugging
  /// blockers one batch of 40 found nothing with seeds 2 and 3 (sessions that
  /// failed), later batches a push that opened the reach (3/3).
  bool more_candidates_when_filtered = true;
  /// (i) Besides each straight line, the same grasp reached "via the front":
  /// the gripper backs straight out to `front_gap_m` in front of the shelf
  /// opening, moves there onto the final grasp's axis and drives straight in
  /// (the reach planner's own straight paths include this one). Used when it
  /// meets strictly fewer objects than the line it replaces. On: BENCHMARKS.md,
  /// issue 12 (bench_real 21/30 at 24.9 s against 19/30 at 31.4 s, same run).
  bool via_front_lines = true;
  double front_gap_m = 0.06;
  /// (j) Targets stay out of the reach lines of the last `remembered_lines`
  /// decisions too (a penalty, TargetScoreWeights::remembered_line, not a
  /// constraint): the line moves with the robot after every push, and without
  /// memory an object pushed out of one line was pushed into the next and
  /// back (bench_real/scene_10: obj_4 to y -0.23, +0.16, -0.23, +0.15, ...).
  /// Lines are remembered per history length, so a repeated call on the same
  /// history gives the same action. 0: no memory; 3 by measurement
  /// (docs/issue12_measurements.md).
  int remembered_lines = 3;
  /// (k) Targets out of the predicted next line: after the push the robot
  /// stands at the target's approaching state (approachStates' first, moved
  /// by the object's displacement), backed off by `predicted_retreat_m` (the
  /// session's retreat) along its -x, and the next line runs from there to the
  /// same grasp. Candidates whose disc meets that line are passed over, up to
  /// `max_next_line_checks` of them; when every one checked is, the best of
  /// those is proposed. On since the 5 s push caps and the lines via the front:
  /// bench_real 13/18 against 10/18 on its six hardest scenes in one run
  /// (BENCHMARKS.md, issue 12, 2026-12-20); off before (docs/issue12_measurements.md).
  bool predict_next_line = true;
  double predicted_retreat_m = 0.15;
  int max_next_line_checks = 20;
  TargetScoreWeights weights;
};

/// One straight reach line and the objects it meets.
struct ReachSweep {
  Pose2 start_base, end_base;   ///< robot base poses (world)
  Pose2 start_gripper, end_gripper;  ///< the gripper reference point at both ends
  SweptVolume volume;
  std::vector<int> blockers;    ///< indices into Scene::objects(), in the order met
  std::vector<int> first_pose;  ///< volume.poses() index where each blocker is met
  /// The end pose's robot clears the shelf (checked only with
  /// HeuristicConfig::clear_end_pose, kImproved; otherwise true).
  bool end_clear = true;
  /// Out of the shelf, across in front of it and straight in (rule i), not
  /// one straight line.
  bool via_front = false;

  /// Whether a disc of radius `r` at (x, y) meets the swept volume.
  bool intersectsDisc(double x, double y, double r) const { return volume.intersectsDisc(x, y, r); }
};

/// The outcome of one target search.
struct TargetChoice {
  bool found = false;
  double x = 0.0, y = 0.0;  ///< target centre, world frame
  int draws = 0;            ///< draws taken
  bool near_regime = false;  ///< from the near region: within near_radius_m, >= min_move_m
  int feasible = 0;         ///< feasible draws seen (kImproved scores all of them)
  /// Feasible draws skipped because approachStates() found no approaching
  /// state for them (require_approach_state).
  int filtered = 0;
  /// Approachable candidates passed over because the object would be in the
  /// predicted next line (HeuristicConfig::predict_next_line).
  int in_next_line = 0;
};

/// What the last next() decided and why, for tests and displays.
struct HeuristicDecision {
  ReachSweep sweep;      ///< the reach line used
  int object = -1;       ///< pushed object (Scene::objects() index) or -1
  TargetChoice target;   ///< its target, when object >= 0
  /// Targets skipped for want of an approaching state in this decision, over
  /// every object searched (target.filtered counts only the last one's).
  int filtered = 0;
  std::string reason;    ///< one line, also lastReason()
};

class StraightLineHeuristic : public ActionSource {
 public:
  /// Throws InputError for a configuration out of range.
  StraightLineHeuristic(HeuristicConfig config, uint64_t seed);

  std::optional<HighLevelAction> next(const sim::World& current,
                                      const std::vector<ActionOutcome>& history) override;
  /// "straight-line-paper" or "straight-line-improved".
  std::string name() const override;

  /// Why the last next() returned what it did, e.g. "no free target for obj_3
  /// outside the swept volume after 2000 draws".
  std::string lastReason() const override { return decision_.reason; }
  const HeuristicDecision& lastDecision() const { return decision_; }
  const HeuristicConfig& config() const { return config_; }
  /// Targets skipped for want of an approaching state, summed over every
  /// next() call of this instance (one session): HeuristicDecision::filtered
  /// accumulated. Repeated calls on the same state count again.
  long long filteredProposals() const override { return filtered_total_; }
  /// kImproved widens its sweep after a failed reach (failed_reach_margin_step_m).
  bool reconsidersFailedReach() const override { return config_.variant == HeuristicVariant::kImproved; }

  /// The direct reach line from the current robot pose: the final gripper yaw
  /// points from the current gripper point at the goal (clamped).
  ReachSweep sweep(const sim::World& world) const;
  /// The reach line ending with gripper yaw `final_yaw` (clamped) and the goal
  /// centre sim::graspDepthTarget() ahead of the gripper point.
  ReachSweep sweepWithYaw(const sim::World& world, double final_yaw) const;
  /// The same with the goal at gripper-frame (depth, lateral) at the end;
  /// `via_front`: out of the shelf, across and straight in (rule i).
  ReachSweep sweepWithGrasp(const sim::World& world, double final_yaw, double depth,
                            double lateral, bool via_front = false) const;
  /// kImproved with clear_end_pose: sweepWithYaw() whose goal is moved within
  /// the grasp window until the end pose's robot clears the shelf
  /// (ReachSweep::end_clear false when no such pose was found; the nominal one
  /// is then kept).
  ReachSweep clearSweepWithYaw(const sim::World& world, double final_yaw, bool via_front = false) const;
  /// (b), (c): a push of the first blocker of `s` that has a target (kept out
  /// of its `failed` targets); each one passed over is said in `passed_over`.
  std::optional<HighLevelAction> pushABlocker(const sim::World& world, const ReachSweep& s,
                                              std::map<int, std::vector<Pose2>>& failed,
                                              const std::string& line_note, uint64_t stream,
                                              std::vector<std::string>& passed_over);

  /// Searches a target for object `index` clear of `sweep` by the variant's
  /// rule; never within target_radius_m of a point in `avoid` (next() passes
  /// an object's failed targets there, kImproved only). With
  /// require_approach_state, only a target approachStates() can approach:
  /// kPaper keeps drawing past one without, kImproved takes its candidates in
  /// score order until one has an approaching state (at most
  /// max_approach_checks failed checks either way).
  /// `stream` selects an independent random stream (next() uses the history
  /// length).
  TargetChoice placeTarget(const sim::World& world, const ReachSweep& sweep, int index,
                           const std::vector<Pose2>& avoid, uint64_t stream) const;

 private:
  const RobotFootprint& footprint(const sim::World& world) const;
  // A world of the scene for approachStates(), made once per scene.
  sim::World& scratch(const sim::World& world) const;
  std::optional<HighLevelAction> nextPaper(const sim::World& world, uint64_t stream);
  std::optional<HighLevelAction> nextImproved(const sim::World& world,
                                              const std::vector<ActionOutcome>& history,
                                              uint64_t stream);
  // Records the decision and returns the push; `note` ends the reason.
  std::optional<HighLevelAction> push(const sim::World& world, int index, const TargetChoice& t,
                                      const std::string& note);

  HeuristicConfig config_;
  uint64_t seed_;
  HeuristicDecision decision_;
  long long filtered_total_ = 0;
  double extra_margin_m_ = 0.0;  ///< added to margin_m by the sweeps of the current next()
  /// (j) The line of each earlier decision, with the history length it was
  /// made at; a deque, so that `remembered_` can point into it.
  std::deque<std::pair<size_t, ReachSweep>> lines_;
  std::vector<const ReachSweep*> remembered_;  ///< the lines the current next() keeps targets out of
  // The footprint depends only on the scene: computed once per scene.
  mutable std::shared_ptr<const sim::Scene> footprint_scene_;
  mutable RobotFootprint footprint_;
  mutable std::unique_ptr<sim::World> scratch_;
};

}  // namespace grtc::planner
