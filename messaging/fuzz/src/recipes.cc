#include "fuzz_support.h"

namespace grtc::fuzz::detail {

Recipe<gm::scene_t> sceneRecipe() {
  return {[](Rng& rng, gm::scene_t& m) {
            m.scene_id = "fuzz" + std::to_string(rng.below(1u << 30));
            m.name = "fuzz.xml";
            m.mjcf = "<mujoco model=\"fuzz\"/>";
          },
          {[](gm::scene_t& m) { m.scene_id += "x"; }, [](gm::scene_t& m) { m.name += "x"; },
           [](gm::scene_t& m) { m.mjcf += " "; }},
          {[](Rng&, gm::scene_t& m) { m.scene_id.clear(); }, [](Rng&, gm::scene_t& m) { m.mjcf.clear(); }}};
}

Recipe<gm::world_state_t> worldRecipe() {
  return {[](Rng& rng, gm::world_state_t& m) {
            m.scene_id = "fuzz";
            m.state_id = 1 + static_cast<int64_t>(rng.below(1000));
            m.sim_time_s = rng.in(0, 100);
            m.source = "fuzz";
            m.snapshot_size = static_cast<int32_t>(1 + rng.below(60));
            for (int i = 0; i < m.snapshot_size; ++i) m.snapshot.push_back(rng.in(-1, 1));
            for (int i = 0; i < 3; ++i) m.robot_pose[i] = rng.in(-1, 1), m.gripper_pose[i] = rng.in(-1, 1);
            m.num_objects = static_cast<int32_t>(1 + rng.below(5));
            for (int i = 0; i < m.num_objects; ++i) {
              m.object_names.push_back(fmt::format("fuzz_obj_{}", i));
              m.object_poses.push_back({rng.in(0, 2), rng.in(-0.5, 0.5), 0.0});
            }
            m.goal_object = "fuzz_obj_0";
          },
          {[](gm::world_state_t& m) { m.scene_id += "x"; },
           [](gm::world_state_t& m) { ++m.snapshot_size, m.snapshot.push_back(0); },
           [](gm::world_state_t& m) {
             ++m.num_objects, m.object_names.push_back("o"), m.object_poses.push_back({0, 0, 0});
           },
           [](gm::world_state_t& m) { m.object_names[0] += "x"; }},
          {[](Rng& rng, gm::world_state_t& m) { m.sim_time_s = badDouble(rng); },
           [](Rng& rng, gm::world_state_t& m) { m.robot_pose[rng.below(3)] = badDouble(rng); },
           [](Rng& rng, gm::world_state_t& m) { m.snapshot[rng.below(m.snapshot.size())] = badDouble(rng); },
           [](Rng& rng, gm::world_state_t& m) { m.object_poses[0][rng.below(3)] = badDouble(rng); },
           [](Rng&, gm::world_state_t& m) { m.state_id = -1; }}};
}

Recipe<gm::action_t> actionRecipe() {
  using A = gm::action_t;
  return {[](Rng& rng, A& m) {
            m.session_id = "fuzz";
            m.action_id = 1 + static_cast<int64_t>(rng.below(1000));
            m.kind = A::KIND_PUSH;
            m.object = word(rng, "fuzz_obj_");
            m.target_x = rng.in(1.4, 1.8), m.target_y = rng.in(-0.3, 0.3);
            m.target_radius = rng.in(0.05, 0.2);
            m.guidance_s = rng.in(0, 10);
          },
          {[](A& m) { m.session_id += "x"; }, [](A& m) { m.object += "x"; }},
          {[](Rng& rng, A& m) { m.kind = badEnum(rng, 2); }, [](Rng& rng, A& m) { m.target_x = badDouble(rng); },
           [](Rng& rng, A& m) { m.target_y = badDouble(rng); }, [](Rng& rng, A& m) { m.guidance_s = badDouble(rng); },
           [](Rng& rng, A& m) { m.target_radius = rng.below(2) ? badDouble(rng) : 0.5; }}};
}

Recipe<gm::plan_request_t> requestRecipe() {
  using R = gm::plan_request_t;
  return {[](Rng& rng, R& m) {
            m.session_id = "fuzz";
            m.request_id = word(rng, "fuzz/0/push/");
            m.worker_id = "fuzz-nobody";
            m.kind = static_cast<int8_t>(1 + rng.below(3));
            m.object = word(rng, "fuzz_obj_");
            m.target_x = rng.in(1.4, 1.8), m.target_y = rng.in(-0.3, 0.3), m.target_radius = 0.1;
            m.scene_id = "fuzz";
            m.start_size = static_cast<int32_t>(1 + rng.below(60));
            for (int i = 0; i < m.start_size; ++i) m.start.push_back(rng.in(-1, 1));
            m.planner = static_cast<int8_t>(1 + rng.below(2));
            m.seed = static_cast<int64_t>(rng.below(1000));
            m.time_limit_s = 1, m.control_duration_s = 1, m.max_linear_mps = 0.1, m.max_angular_rps = 0.1;
            m.goal_bias = 0.5;
            m.try_direct = rng.below(2);
          },
          {[](R& m) { m.request_id += "x"; }, [](R& m) { m.worker_id += "x"; }, [](R& m) { m.object += "x"; },
           [](R& m) { ++m.start_size, m.start.push_back(0); }},
          {[](Rng& rng, R& m) { m.kind = badEnum(rng, 3); }, [](Rng& rng, R& m) { m.planner = badEnum(rng, 2); },
           [](Rng& rng, R& m) { m.target_x = badDouble(rng); }, [](Rng& rng, R& m) { m.time_limit_s = badDouble(rng); },
           [](Rng& rng, R& m) { m.start[rng.below(m.start.size())] = badDouble(rng); },
           [](Rng& rng, R& m) { m.goal_bias = badDouble(rng); }, [](Rng&, R& m) { m.seed = -1; }}};
}

// The plain request's recipe, nested, plus the margins.
Recipe<gm::margined_plan_request_t> marginedRequestRecipe() {
  using M = gm::margined_plan_request_t;
  const Recipe<gm::plan_request_t> inner = requestRecipe();
  Recipe<M> r;
  r.plausible = [inner](Rng& rng, M& m) {
    inner.plausible(rng, m.request);
    m.shelf_clearance_m = rng.in(0, 0.02);
    m.grasp_depth_margin_m = rng.in(0, 0.01), m.grasp_lateral_margin_m = rng.in(0, 0.004);
  };
  for (const auto& g : inner.grow) r.grow.push_back([g](M& m) { g(m.request); });
  for (const auto& s : inner.spoil) r.spoil.push_back([s](Rng& rng, M& m) { s(rng, m.request); });
  r.spoil.push_back([](Rng& rng, M& m) { m.shelf_clearance_m = badDouble(rng); });
  r.spoil.push_back([](Rng& rng, M& m) { m.grasp_depth_margin_m = badDouble(rng); });
  r.spoil.push_back([](Rng&, M& m) { m.grasp_lateral_margin_m = -0.01; });
  return r;
}

Recipe<gm::plan_progress_t> progressRecipe() {
  using P = gm::plan_progress_t;
  return {[](Rng& rng, P& m) {
            m.session_id = "fuzz", m.request_id = word(rng, "fuzz/0/push/"), m.worker_id = "fuzz-nobody";
            m.elapsed_s = rng.in(0, 10), m.budget_s = 10;
            m.propagations = static_cast<int64_t>(rng.below(10000)), m.tree_motions = m.propagations / 2;
          },
          {[](P& m) { m.request_id += "x"; }, [](P& m) { m.worker_id += "x"; }},
          {[](Rng& rng, P& m) { m.elapsed_s = badDouble(rng); }, [](Rng& rng, P& m) { m.budget_s = badDouble(rng); },
           [](Rng&, P& m) { m.propagations = -5; }}};
}

Recipe<gm::plan_result_t> resultRecipe() {
  using P = gm::plan_result_t;
  return {[](Rng& rng, P& m) {
            m.session_id = "fuzz", m.request_id = word(rng, "fuzz/0/push/"), m.worker_id = "fuzz-nobody";
            m.success = false;  // a success needs a final state: keep it plainly a failure
            m.failure_reason = "fuzz";
            m.planning_time_s = rng.in(0, 10);
            m.seed = static_cast<int64_t>(rng.below(1000));
            m.closest_goal_distance = -1;
            m.num_controls = static_cast<int32_t>(1 + rng.below(20));
            randomControls(rng, m.num_controls, m.controls, m.durations_s);
            m.final_size = 0;
          },
          {[](P& m) { m.request_id += "x"; }, [](P& m) { m.failure_reason += "x"; },
           [](P& m) { ++m.num_controls, m.controls.push_back({0, 0, 0}), m.durations_s.push_back(1); },
           [](P& m) { ++m.final_size, m.final_state.push_back(0); }},
          {[](Rng& rng, P& m) { m.planning_time_s = badDouble(rng); },
           [](Rng& rng, P& m) { m.controls[rng.below(m.controls.size())][rng.below(3)] = badDouble(rng); },
           [](Rng& rng, P& m) { m.durations_s[rng.below(m.durations_s.size())] = badDouble(rng); },
           [](Rng& rng, P& m) { m.closest_goal_distance = badDouble(rng); }}};
}

Recipe<gm::plan_cancel_t> cancelRecipe() {
  using C = gm::plan_cancel_t;
  return {[](Rng& rng, C& m) {
            m.session_id = "fuzz", m.request_id = word(rng, "fuzz/0/push/"), m.worker_id = "fuzz-nobody";
            m.reason = "fuzz";
          },
          {[](C& m) { m.request_id += "x"; }, [](C& m) { m.reason += "x"; }},
          {[](Rng&, C& m) { m.request_id.clear(); }, [](Rng&, C& m) { m.worker_id.assign(300, 'w'); }}};
}

Recipe<gm::action_outcome_t> outcomeRecipe() {
  using O = gm::action_outcome_t;
  return {[](Rng& rng, O& m) {
            m.session_id = "fuzz", m.action_index = static_cast<int32_t>(rng.below(20));
            m.action = "push obj_1 to (1.5, 0.0)", m.object = "obj_1";
            m.target_x = rng.in(1.2, 1.8), m.target_y = rng.in(-0.3, 0.3);
            m.success = false, m.failed_phase = "push", m.reason = "fuzz";
          },
          {[](O& m) { m.action += "x"; }, [](O& m) { m.reason += "x"; }},
          {[](Rng&, O& m) { m.session_id.clear(); }, [](Rng&, O& m) { m.action_index = -1; },
           [](Rng&, O& m) { m.target_x = std::numeric_limits<double>::quiet_NaN(); }}};
}

Recipe<gm::worker_heartbeat_t> heartbeatRecipe() {
  using H = gm::worker_heartbeat_t;
  return {[](Rng& rng, H& m) {
            m.worker_id = "fuzz-nobody", m.host = "fuzz", m.pid = static_cast<int32_t>(1 + rng.below(30000));
            m.busy = false, m.requests_done = static_cast<int64_t>(rng.below(100));
          },
          {[](H& m) { m.worker_id += "x"; }, [](H& m) { m.host += "x"; }},
          {[](Rng&, H& m) { m.pid = -1; }, [](Rng&, H& m) { m.busy = true, m.request_id.clear(); },
           [](Rng&, H& m) { m.bad_messages = -1; }}};
}

Recipe<gm::exec_request_t> execRequestRecipe() {
  using E = gm::exec_request_t;
  return {[](Rng& rng, E& m) {
            m.session_id = "fuzz", m.exec_id = word(rng, "fuzz-exec-"), m.label = "fuzz";
            m.start_state_id = 1 + static_cast<int64_t>(rng.below(1000));
            m.num_controls = static_cast<int32_t>(1 + rng.below(20));
            randomControls(rng, m.num_controls, m.controls, m.durations_s);
          },
          {[](E& m) { m.exec_id += "x"; }, [](E& m) { m.label += "x"; },
           [](E& m) { ++m.num_controls, m.controls.push_back({0, 0, 0}), m.durations_s.push_back(1); }},
          {[](Rng& rng, E& m) { m.controls[rng.below(m.controls.size())][rng.below(3)] = badDouble(rng); },
           [](Rng& rng, E& m) { m.durations_s[rng.below(m.durations_s.size())] = badDouble(rng); },
           [](Rng&, E& m) { m.durations_s[0] = -1; }}};
}

Recipe<gm::exec_status_t> execStatusRecipe() {
  using S = gm::exec_status_t;
  return {[](Rng& rng, S& m) {
            m.session_id = "fuzz", m.exec_id = word(rng, "fuzz-exec-"), m.state = S::STATE_RUNNING;
            m.controls_total = static_cast<int32_t>(1 + rng.below(20)), m.controls_done = 0;
          },
          {[](S& m) { m.exec_id += "x"; }, [](S& m) { m.reason += "x"; }},
          {[](Rng& rng, S& m) { m.state = badEnum(rng, 4); },
           [](Rng&, S& m) { m.controls_done = m.controls_total + 1; }}};
}

Recipe<gm::observed_state_t> observedRecipe() {
  using O = gm::observed_state_t;
  return {[](Rng& rng, O& m) {
            m.scene_id = "fuzz", m.based_on_state_id = 1 + static_cast<int64_t>(rng.below(100));
            m.observation_id = 1 + static_cast<int64_t>(rng.below(100)), m.observed_utime = 1;
            m.robot_pose[0] = rng.in(0, 1), m.robot_pose[1] = rng.in(-0.5, 0.5), m.robot_pose[2] = 0;
            m.num_objects = 1, m.object_names = {"obj_1"}, m.object_poses = {{1.5, 0, 0.05, 1, 0, 0, 0}};
          },
          {[](O& m) { m.exec_id += "x"; }, [](O& m) { ++m.num_objects, m.object_names.push_back("obj_2"), m.object_poses.push_back({1.4, 0.1, 0.05, 1, 0, 0, 0}); }},
          {[](Rng& rng, O& m) { m.robot_pose[rng.below(3)] = badDouble(rng); },
           [](Rng&, O& m) { m.object_poses[0][3] = 2.0; },  // not a unit quaternion
           [](Rng&, O& m) { m.observed_utime = -1; }}};
}

// Every estop the fuzzer sends is spoiled or has seq 0: a valid ENGAGE would
// halt a robot mid-test.
Recipe<gm::estop_t> estopRecipe() {
  using E = gm::estop_t;
  return {[](Rng&, E& m) { m.command = E::COMMAND_RESET, m.reason = "fuzz"; },
          {[](E& m) { m.reason += "x"; }},
          {[](Rng& rng, E& m) { m.command = badEnum(rng, 2); }, [](Rng&, E& m) { m.reason.assign(3000, 'r'); }}};
}

Recipe<gm::bridge_status_t> bridgeStatusRecipe() {
  using B = gm::bridge_status_t;
  return {[](Rng& rng, B& m) {
            m.backend = "fuzz", m.state = B::STATE_IDLE, m.controls_total = static_cast<int32_t>(rng.below(20));
          },
          {[](B& m) { m.last_refusal += "x"; }},
          {[](Rng& rng, B& m) { m.state = badEnum(rng, 3); }, [](Rng& rng, B& m) { m.twist[0] = badDouble(rng); },
           [](Rng&, B& m) { m.controls_done = m.controls_total + 1; }}};
}

Recipe<gm::session_status_t> sessionRecipe() {
  using S = gm::session_status_t;
  return {[](Rng& rng, S& m) {
            m.session_id = "fuzz", m.scene_id = "fuzz", m.state = "waiting", m.source = "fuzz";
            m.session_budget_s = 300, m.session_elapsed_s = rng.in(0, 300);
            m.num_active = static_cast<int32_t>(rng.below(3));
            for (int i = 0; i < m.num_active; ++i)
              m.active_requests.push_back(word(rng, "fuzz/0/push/")), m.active_workers.push_back("fuzz-nobody");
          },
          {[](S& m) { m.state += "x"; }, [](S& m) { m.action += "x"; },
           [](S& m) { ++m.num_active, m.active_requests.push_back("r"), m.active_workers.push_back("w"); }},
          {[](Rng& rng, S& m) { m.phase_elapsed_s = badDouble(rng); },
           [](Rng& rng, S& m) { m.session_budget_s = badDouble(rng); },
           [](Rng&, S& m) { m.successful_actions = m.proposed_actions + 1; }}};
}

}  // namespace grtc::fuzz::detail
