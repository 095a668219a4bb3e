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
  src/push_problem.cc
  src/subproblem.cc
  src/guided_session.cc
  src/plan.cc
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
