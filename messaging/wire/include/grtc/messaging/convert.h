// Between the planning core's types and the messages that carry them. Every
// "from message" function checks what needs the scene (snapshot size, object
// names) and throws InputError naming the field.
#pragma once

#include <memory>
#include <string>

#include "grtc/planner/plan.h"
#include "grtc/planner/subproblem.h"
#include "grtc/sim/world.h"
#include "grtc_msgs/action_t.hpp"
#include "grtc_msgs/exec_request_t.hpp"
#include "grtc_msgs/exec_status_t.hpp"
#include "grtc_msgs/margined_plan_request_t.hpp"
#include "grtc_msgs/observed_state_t.hpp"
#include "grtc_msgs/plan_request_t.hpp"
#include "grtc_msgs/plan_result_t.hpp"
#include "grtc_msgs/world_state_t.hpp"

namespace grtc::msg {

/// 16 hex digits: FNV-1a 64 of the MJCF text (stable across machines).
std::string sceneIdOf(const std::string& mjcf);

/// Plans travel as controls[n][3] + durations_s[n] (plan_result_t, exec_request_t).
template <class M>
void putPlan(const planner::Plan& plan, M& msg) {
  msg.num_controls = static_cast<int32_t>(plan.controls.size());
  msg.controls.clear();
  for (const auto& c : plan.controls) msg.controls.push_back({c.vx, c.vy, c.wz});
  msg.durations_s = plan.durations_s;
}
template <class M>
planner::Plan takePlan(const M& msg) {
  planner::Plan plan;
  for (const auto& c : msg.controls) plan.controls.push_back({c[0], c[1], c[2]});
  plan.durations_s = msg.durations_s;
  return plan;
}

/// The action an action_t carries (its radius always set: a validated push
/// carries one). Session, id, guidance time and reason are the receiver's.
planner::HighLevelAction actionOf(const grtc_msgs::action_t& m);
/// `a` as an action_t (kind, object, target, radius: the action's own, else
/// `default_radius_m`; 0 for a reach); the sender fills in the rest.
grtc_msgs::action_t actionMessageOf(const planner::HighLevelAction& a, double default_radius_m);

/// The request for `sub` (its config's callbacks are not carried).
grtc_msgs::plan_request_t requestFor(const planner::Subproblem& sub, const std::string& session_id,
                                     const std::string& request_id, const std::string& worker_id,
                                     const std::string& scene_id, int64_t start_state_id);
/// The subproblem a request describes; throws InputError if it does not fit `scene`.
planner::Subproblem subproblemOf(const grtc_msgs::plan_request_t& req, const sim::Scene& scene);

/// The margins a margined_plan_request_t carries (planner::applyMargins puts them into a subproblem).
planner::ExecutionMargins marginsOf(const grtc_msgs::margined_plan_request_t& m);
/// `req` with margins, for GRTC_PLAN_REQUEST_MARGINED.
grtc_msgs::margined_plan_request_t marginedRequestFor(const grtc_msgs::plan_request_t& req,
                                                      const planner::ExecutionMargins& margins);

grtc_msgs::plan_result_t resultMessageFor(const planner::PlanResult& r, const grtc_msgs::plan_request_t& req,
                                          const std::string& worker_id);
/// Plan, flags, reason, time, stats; resim is left empty (the receiver re-simulates).
planner::PlanResult resultOf(const grtc_msgs::plan_result_t& m);

/// The state of `world` as the state server publishes it.
grtc_msgs::world_state_t worldStateOf(const sim::World& world, const std::string& scene_id, int64_t state_id,
                                      const std::string& source);
/// The snapshot of a world-state message; throws InputError if it does not fit `scene`.
sim::Snapshot snapshotOf(const grtc_msgs::world_state_t& m, const sim::Scene& scene);

/// The REFUSED status answering `req`: nothing ran, the world is still at
/// `current_state_id`.
grtc_msgs::exec_status_t refusalOf(const grtc_msgs::exec_request_t& req, const std::string& reason,
                                   int64_t current_state_id);

/// An observation of `world` made at `observed_utime` (the observer's clock) as
/// the robot bridge publishes it (poses only).
grtc_msgs::observed_state_t observedStateOf(const sim::World& world, const std::string& scene_id,
                                            int64_t observed_utime);
/// Puts an observation's poses into `world` and holds everything still
/// (velocities, controls and solver warm start zero: an observation has no
/// velocities). Objects tilted less than 0.01 rad are set exactly upright
/// (cylinders unrotated, boxes keep their yaw): measurement noise, not a
/// state. Throws InputError unless it names exactly the scene's objects.
void applyObserved(const grtc_msgs::observed_state_t& m, sim::World& world);

}  // namespace grtc::msg
