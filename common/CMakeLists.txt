add_library(grtc_common INTERFACE)
target_include_directories(grtc_common INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
