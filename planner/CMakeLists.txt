# grtc_planner: RTC planning with OMPL over MuJoCo (no LCM here).
add_library(grtc_planner
  src/physics_state_space.cc
  src/physics_propagator.cc
  src/physics_goal.cc
  src/grasp_goal.cc
  src/robot_footprint.cc
  src/straight_line_heuristic.cc
  src/actions.cc
  src/scripted_source.cc
  src/action_source_factory.cc
  src/tuning_options.cc
  src/push_problem.cc
  src/subproblem.cc
  src/background_reach.cc
  src/guided_session.cc
  src/session_report.cc
  src/rtc_planner.cc)
target_include_directories(grtc_planner PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(grtc_planner PUBLIC grtc_sim grtc::ompl nlohmann_json::nlohmann_json)
grtc_warnings(grtc_planner)

add_executable(grtc-plan apps/grtc_plan_main.cc)
target_link_libraries(grtc-plan PRIVATE grtc_planner CLI11::CLI11)
grtc_warnings(grtc-plan)

add_executable(grtc-guide apps/grtc_guide_main.cc)
target_link_libraries(grtc-guide PRIVATE grtc_planner CLI11::CLI11)
grtc_warnings(grtc-guide)

# grtc-coordinator: Guided-RTC sessions over the bus (planner/coordinator).
add_library(grtc_coordinator
  coordinator/src/console_source.cc
  coordinator/src/coordinator.cc
  coordinator/src/enums.cc
  coordinator/src/outcome_reporter.cc
  coordinator/src/plan_verifier.cc
  coordinator/src/remote_executor.cc
  coordinator/src/remote_solve.cc
  coordinator/src/remote_solver.cc
  coordinator/src/session_record.cc
  coordinator/src/system_view.cc
  coordinator/src/worker_registry.cc)
target_include_directories(grtc_coordinator PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/coordinator/include)
target_link_libraries(grtc_coordinator PUBLIC grtc_wire)
grtc_warnings(grtc_coordinator)

add_executable(grtc-coordinator apps/grtc_coordinator_main.cc)
target_link_libraries(grtc-coordinator PRIVATE grtc_coordinator CLI11::CLI11)
grtc_warnings(grtc-coordinator)

# grtc_worker: the planning worker process's core (LCM via grtc_wire).
add_library(grtc_worker worker/src/worker.cc)
target_include_directories(grtc_worker PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/worker/include)
target_link_libraries(grtc_worker PUBLIC grtc_wire Threads::Threads)
grtc_warnings(grtc_worker)

add_executable(grtc-worker apps/grtc_worker_main.cc)
target_link_libraries(grtc-worker PRIVATE grtc_worker CLI11::CLI11)
grtc_warnings(grtc-worker)

# grtc-replay: session logs read back, timeline, statistics, deterministic replanning (planner/replay).
add_library(grtc_replay replay/src/session_replay.cc replay/src/replay_format.cc replay/src/session_table.cc
  replay/src/session_video.cc)
target_include_directories(grtc_replay PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/replay/include)
target_link_libraries(grtc_replay PUBLIC grtc_wire nlohmann_json::nlohmann_json)
grtc_warnings(grtc_replay)

add_executable(grtc-replay apps/grtc_replay_main.cc)
# The executable alone draws 3D frames (--view 3d): the library stays free of GL.
target_link_libraries(grtc-replay PRIVATE grtc_replay grtc_render3d CLI11::CLI11)
grtc_warnings(grtc-replay)
