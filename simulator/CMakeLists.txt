# grtc_sim: scenes, MuJoCo physics, validity, goal predicate, scene pictures.
add_library(grtc_sim
  src/scene_spec.cc
  src/scene.cc
  src/mujoco_guard.cc
  src/world.cc)
target_include_directories(grtc_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(grtc_sim PUBLIC grtc_common grtc::mujoco Eigen3::Eigen fmt::fmt spdlog::spdlog)
grtc_warnings(grtc_sim)
