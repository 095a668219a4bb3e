# grtc_render3d: MuJoCo's own renderer (mjv/mjr) on a headless GL context or
# a window's. Its own target so that grtc_sim and the nodes that do not draw
# link no GL (DEVELOPERS.md, layers).
add_library(grtc_render3d
  src/headless_gl.cc
  src/view3d.cc
  src/video3d.cc)
target_include_directories(grtc_render3d PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_include_directories(grtc_render3d SYSTEM PRIVATE ${EGL_INCLUDE_DIR} ${OSMESA_INCLUDE_DIR})
target_link_libraries(grtc_render3d PUBLIC grtc_sim PRIVATE PkgConfig::CAIRO fmt::fmt ${CMAKE_DL_LIBS})
grtc_warnings(grtc_render3d)
