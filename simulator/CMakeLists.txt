# grtc_sim: scenes, MuJoCo physics, validity, goal predicate, scene pictures.
add_library(grtc_sim
  src/scene_spec.cc
  src/scene.cc
  src/mujoco_guard.cc
  src/plane_cylinder.cc
  src/grasp.cc
  src/world.cc
  src/plan.cc)
target_include_directories(grtc_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(grtc_sim PUBLIC grtc_common grtc::mujoco Eigen3::Eigen fmt::fmt spdlog::spdlog PRIVATE nlohmann_json::nlohmann_json)
grtc_warnings(grtc_sim)

# Scene tools: the random scene generator, top-down pictures (cairo) and
# videos of them (the ffmpeg command, run as a child process).
target_sources(grtc_sim PRIVATE
  src/scene_generator.cc
  src/scene_render.cc
  src/plan_overlay.cc
  src/frame_render.cc
  src/ffmpeg_pipe.cc
  src/video.cc
  src/video_timeline.cc)
target_link_libraries(grtc_sim PRIVATE PkgConfig::CAIRO nlohmann_json::nlohmann_json)

add_subdirectory(render3d)

add_executable(grtc-scene apps/grtc_scene_main.cc)
target_link_libraries(grtc-scene PRIVATE grtc_sim grtc_render3d CLI11::CLI11)
grtc_warnings(grtc-scene)
add_subdirectory(server)
add_subdirectory(viewer)
