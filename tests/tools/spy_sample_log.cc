// spy_sample_log OUT [--key FILE] [--truncate CHANNEL]: an LCM log holding one
// message of every GRTC type on its channel, published through the project's
// own msg::Bus (headers filled, signed when given a lab key) and recorded by
// msg::SessionLog, as a session log records them. It covers the types a short
// session never sends (the console's actions, e-stops, the lcm backend's
// twists and mocap frames) for tests/tools/spy_types_test.sh.
// --truncate CHANNEL adds one encoding of that channel's type cut short by 4
// bytes: a message the Java check must refuse.
#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <memory>

#include "grtc/common/errors.h"
#include "grtc/common/tool_main.h"
#include "grtc/messaging/auth.h"
#include "grtc/messaging/bus.h"
#include "grtc/messaging/channels.h"
#include "grtc/messaging/memory_bus.h"
#include "grtc/messaging/session_log.h"
#include "grtc_msgs/action_outcome_t.hpp"
#include "grtc_msgs/action_t.hpp"
#include "grtc_msgs/bridge_status_t.hpp"
#include "grtc_msgs/estop_t.hpp"
#include "grtc_msgs/exec_request_t.hpp"
#include "grtc_msgs/exec_status_t.hpp"
#include "grtc_msgs/margined_plan_request_t.hpp"
#include "grtc_msgs/mocap_t.hpp"
#include "grtc_msgs/observed_state_t.hpp"
#include "grtc_msgs/plan_cancel_t.hpp"
#include "grtc_msgs/plan_progress_t.hpp"
#include "grtc_msgs/plan_request_t.hpp"
#include "grtc_msgs/plan_result_t.hpp"
#include "grtc_msgs/robot_twist_t.hpp"
#include "grtc_msgs/scene_t.hpp"
#include "grtc_msgs/session_status_t.hpp"
#include "grtc_msgs/worker_heartbeat_t.hpp"
#include "grtc_msgs/world_state_t.hpp"

namespace {
using namespace grtc;
namespace gm = grtc_msgs;
namespace ch = grtc::msg::channel;

gm::plan_request_t request() {
  gm::plan_request_t m{};
  m.session_id = "spy";
  m.request_id = "spy/0/reach/0";
  m.worker_id = "worker-spy-1";
  m.kind = gm::plan_request_t::KIND_REACH;
  m.scene_id = "0123456789abcdef";
  m.start_state_id = 1;
  m.start_size = 3;
  m.start = {0.5, -0.25, 1e-9};
  m.planner = gm::plan_request_t::PLANNER_RRT;
  m.seed = 7;
  m.time_limit_s = 5;
  m.control_duration_s = 0.5;
  m.max_linear_mps = m.max_angular_rps = 0.05;
  m.goal_bias = 0.05;
  m.try_direct = true;
  return m;
}

// One message of every type, each with its arrays and strings non-empty so
// that a wrong length or order in the Java classes shows.
void publishAll(msg::Bus& bus) {
  gm::scene_t scene{};
  scene.scene_id = "0123456789abcdef";
  scene.name = "spy.xml";
  scene.mjcf = "<mujoco model=\"spy\"><worldbody/></mujoco>";
  bus.publish(ch::kScene, scene);

  gm::world_state_t world{};
  world.scene_id = scene.scene_id;
  world.state_id = 1;
  world.source = "sim";
  world.snapshot_size = 2;
  world.snapshot = {0.0, 1.5};
  world.robot_pose[0] = 0.1;
  world.gripper_pose[2] = -0.5;
  world.num_objects = 2;
  world.object_names = {"obj_1", "goal"};
  world.object_poses = {{1.3, 0.1, 0.0}, {1.6, -0.1, 3.1}};
  world.goal_object = "goal";
  bus.publish(ch::kWorldState, world);

  gm::action_t action{};
  action.session_id = "spy";
  action.action_id = 1;
  action.kind = gm::action_t::KIND_PUSH;
  action.object = "obj_1";
  action.target_x = 1.4;
  action.target_y = 0.2;
  bus.publish(ch::kAction, action);
  action.reason = "obj_1 blocks the straight reach";
  bus.publish(ch::kSuggestion, action);

  gm::plan_request_t req = request();
  bus.publish(ch::kPlanRequest, req);
  gm::margined_plan_request_t margined{};
  margined.request = request();
  margined.shelf_clearance_m = 0.01;
  bus.publish(ch::kPlanRequestMargined, margined);

  gm::plan_progress_t progress{};
  progress.session_id = "spy";
  progress.request_id = req.request_id;
  progress.worker_id = req.worker_id;
  progress.elapsed_s = 0.5;
  progress.budget_s = 5;
  progress.propagations = 100;
  bus.publish(ch::kPlanProgress, progress);

  gm::plan_result_t result{};
  result.session_id = "spy";
  result.request_id = req.request_id;
  result.worker_id = req.worker_id;
  result.success = result.exact = result.verified = true;
  result.closest_goal_distance = -1;
  result.num_controls = 2;
  result.controls = {{0.05, 0, 0}, {0, 0.05, 0.01}};
  result.durations_s = {0.5, 1.0};
  result.final_size = 2;
  result.final_state = {0.25, 0.5};
  bus.publish(ch::kPlanResult, result);

  gm::plan_cancel_t cancel{};
  cancel.session_id = "spy";
  cancel.request_id = req.request_id;
  cancel.reason = "race won by worker-spy-2";
  bus.publish(ch::kPlanCancel, cancel);

  gm::worker_heartbeat_t beat{};
  beat.worker_id = req.worker_id;
  beat.host = "spy";
  beat.pid = 1;
  bus.publish(ch::kWorkerHeartbeat, beat);

  gm::exec_request_t exec{};
  exec.session_id = "spy";
  exec.exec_id = "spy/exec/1";
  exec.label = "reach";
  exec.start_state_id = 1;
  exec.num_controls = 1;
  exec.controls = {{0.05, 0, 0}};
  exec.durations_s = {0.5};
  bus.publish(ch::kExecRequest, exec);

  gm::exec_status_t status{};
  status.session_id = "spy";
  status.exec_id = exec.exec_id;
  status.state = gm::exec_status_t::STATE_DONE;
  status.controls_done = status.controls_total = 1;
  status.result_state_id = 2;
  bus.publish(ch::kExecStatus, status);

  gm::session_status_t session{};
  session.session_id = "spy";
  session.scene_id = scene.scene_id;
  session.state = "reach";
  session.source = "heuristic";
  session.num_active = 1;
  session.active_requests = {req.request_id};
  session.active_workers = {req.worker_id};
  bus.publish(ch::kSessionStatus, session);

  gm::action_outcome_t outcome{};
  outcome.session_id = "spy";
  outcome.action = "push obj_1 to (1.400, 0.200)";
  outcome.object = "obj_1";
  outcome.success = true;
  bus.publish(ch::kActionOutcome, outcome);

  gm::observed_state_t observed{};
  observed.scene_id = scene.scene_id;
  observed.based_on_state_id = 1;
  observed.observation_id = 1;
  observed.observed_utime = 1;
  observed.num_objects = 1;
  observed.object_names = {"goal"};
  observed.object_poses = {{1.6, -0.1, 0.45, 1, 0, 0, 0}};
  bus.publish(ch::kObservedState, observed);

  gm::estop_t estop{};
  estop.command = gm::estop_t::COMMAND_ENGAGE;
  estop.reason = "spy sample";
  bus.publish(ch::kEstop, estop);

  gm::bridge_status_t bridge{};
  bridge.backend = "lcm";
  bridge.state = gm::bridge_status_t::STATE_ESTOP;
  bridge.twist[1] = 0.01;
  bridge.last_refusal = "spy/exec/0: estop";
  bus.publish(ch::kBridgeStatus, bridge);

  gm::robot_twist_t twist{};
  twist.vx = 0.05;
  twist.valid_for_s = 0.2;
  bus.publish(ch::kRobotTwist, twist);

  gm::mocap_t mocap{};
  mocap.capture_utime = 1;
  mocap.num_bodies = 2;
  mocap.body_ids = {"robot", "goal"};
  mocap.poses = {{0, 0, 0, 1, 0, 0, 0}, {1.6, -0.1, 0.45, 1, 0, 0, 0}};
  bus.publish(ch::kMocap, mocap);
}
}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "spy_sample_log: writes an LCM log with one message of every GRTC type (tests of grtc_msgs.jar).\n"
      "Exit codes: 0 written, 2 bad input, 3 internal error."};
  std::string out, key_file, truncate;
  app.add_option("OUT", out, "the log file to write")->required();
  app.add_option("--key", key_file, msg::kKeyOptionHelp);
  app.add_option("--truncate", truncate, "also log one message of this channel cut short by 4 bytes");
  return runTool("spy_sample_log", app, argc, argv, [&] {
    auto raw = std::make_shared<msg::MemoryBus>();
    msg::SessionLog log(*raw, out);
    msg::Bus bus(raw, "spy-sample-1", systemClock(), key_file.empty() ? msg::BusAuth{} : msg::labAuth(key_file));
    publishAll(bus);
    if (!truncate.empty()) {
      if (truncate != ch::kScene) throw InputError(fmt::format("--truncate: only {} is supported, got '{}'", ch::kScene, truncate));
      gm::scene_t scene{};
      scene.scene_id = "0123456789abcdef";
      scene.mjcf = "<mujoco/>";
      const std::vector<uint8_t> bytes = msg::encode(scene);
      bus.publishRaw(ch::kScene, bytes.data(), bytes.size() - 4);
    }
    raw->handleAll();
    fmt::print("{}: {} events\n", out, log.events());
    return kExitOk;
  });
}
