# robot_bridge/: executing plans on a robot (issue 6).

# --- grtc_real_world: the `sim` backend's stand-in for the real world -------
# A separate MuJoCo world with seeded differences from the planner's model
# (perturbation.h, real_world.h, docs/real_world.md). Physics only: no LCM.
add_library(grtc_real_world
  src/perturbation.cc
  src/real_world.cc)
target_include_directories(grtc_real_world PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(grtc_real_world PUBLIC grtc_sim PRIVATE fmt::fmt)
grtc_warnings(grtc_real_world)
# --- end grtc_real_world -----------------------------------------------------

# --- grtc_bridge_safety: the bridge's own safety rules ----------------------
# Plain geometry (twist and acceleration limits, workspace, plan checks): no
# physics, no planner, no bus, so it links none of MuJoCo, OMPL or LCM.
add_library(grtc_bridge_safety src/safety.cc)
target_include_directories(grtc_bridge_safety PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(grtc_bridge_safety PUBLIC grtc_common PRIVATE fmt::fmt)
grtc_warnings(grtc_bridge_safety)

# --- grtc_bridge: the bridge (backends, the bus-facing loop) ----------------
add_library(grtc_bridge
  src/backends.cc
  src/bridge.cc
  src/bridge_run.cc)
target_include_directories(grtc_bridge PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(grtc_bridge PUBLIC grtc_bridge_safety grtc_real_world grtc_wire PRIVATE fmt::fmt)
grtc_warnings(grtc_bridge)

add_executable(grtc-bridge apps/grtc_bridge_main.cc)
target_link_libraries(grtc-bridge PRIVATE grtc_bridge CLI11::CLI11)
grtc_warnings(grtc-bridge)

add_executable(grtc-estop apps/grtc_estop_main.cc)
target_link_libraries(grtc-estop PRIVATE grtc_bus CLI11::CLI11)
grtc_warnings(grtc-estop)
set_target_properties(grtc-bridge grtc-estop PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/robot_bridge)

# --- grtc-robot-sim: the reference driver for grtc-bridge's lcm backend -----
# A simulated robot behind robot_twist_t / mocap_t (docs/robot_driver.md):
# SimulatedRealWorld at the clock's pace, its own command watchdog, mocap
# frames. The driver is the library grtc_robot_sim (a msg::Node, tested on a
# fake clock); grtc-robot-sim is its thin main.
add_library(grtc_robot_sim src/robot_sim_driver.cc)
target_include_directories(grtc_robot_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(grtc_robot_sim PUBLIC grtc_real_world grtc_wire PRIVATE fmt::fmt)
grtc_warnings(grtc_robot_sim)

add_executable(grtc-robot-sim apps/grtc_robot_sim_main.cc)
target_link_libraries(grtc-robot-sim PRIVATE grtc_robot_sim CLI11::CLI11 fmt::fmt)
grtc_warnings(grtc-robot-sim)
set_target_properties(grtc-robot-sim PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/robot_bridge)
# --- end grtc-robot-sim ------------------------------------------------------
