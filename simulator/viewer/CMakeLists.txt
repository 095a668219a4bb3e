# grtc_viewer: grtc-viewer's node (no window) and its GLFW window; grtc-viewer.
add_library(grtc_viewer
  src/viewer_node.cc
  src/glfw_view.cc)
target_include_directories(grtc_viewer PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(grtc_viewer PUBLIC grtc_wire grtc_render3d PRIVATE glfw fmt::fmt spdlog::spdlog)
grtc_warnings(grtc_viewer)

add_executable(grtc-viewer apps/grtc_viewer_main.cc)
target_link_libraries(grtc-viewer PRIVATE grtc_viewer CLI11::CLI11)
grtc_warnings(grtc-viewer)
