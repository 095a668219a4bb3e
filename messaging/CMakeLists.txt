# grtc_messaging: the typed bus over LCM, message validation, conversions
# between planning-core types and messages, session logs. The planning core
# (planner/, simulator/) does not depend on it.
add_library(grtc_messaging
  src/bus.cc
  src/validate.cc
  src/convert.cc
  src/session_log.cc)
target_include_directories(grtc_messaging PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(grtc_messaging PUBLIC grtc_lcmtypes grtc_planner fmt::fmt spdlog::spdlog)
grtc_warnings(grtc_messaging)

# grtc-bus-fuzz: hostile datagrams on every GRTC channel (fault injection).
add_executable(grtc-bus-fuzz apps/grtc_bus_fuzz_main.cc)
target_link_libraries(grtc-bus-fuzz PRIVATE grtc_messaging CLI11::CLI11)
grtc_warnings(grtc-bus-fuzz)
