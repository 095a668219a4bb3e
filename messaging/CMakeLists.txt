# The messaging layers, bottom up (DEVELOPERS.md, "Layers"):
#   grtc_bus  (bus/)  the transport (RawBus over LCM, memory, log files), the
#                     typed bus with checked decoding, validation and
#                     de-duplication, the lab key's message authentication
#                     (libsodium, private), session logs. Needs only LCM and
#                     the generated types: no planner, no physics.
#   grtc_wire (wire/) conversions between the planning core's types and the
#                     messages; the executors' endpoint of the execution
#                     protocol (exec_endpoint.h). Sits above the core
#                     (grtc_planner).
add_library(grtc_bus
  bus/src/lcm_bus.cc
  bus/src/memory_bus.cc
  bus/src/log_bus.cc
  bus/src/bus.cc
  bus/src/auth.cc
  bus/src/validate.cc
  bus/src/session_log.cc
  bus/src/node_loop.cc)
target_include_directories(grtc_bus PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/bus/include)
target_link_libraries(grtc_bus PUBLIC grtc_lcmtypes grtc_common fmt::fmt spdlog::spdlog PRIVATE PkgConfig::SODIUM)
grtc_warnings(grtc_bus)

add_library(grtc_wire
  wire/src/convert.cc
  wire/src/exec_endpoint.cc)
target_include_directories(grtc_wire PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/wire/include)
target_link_libraries(grtc_wire PUBLIC grtc_bus grtc_planner)
grtc_warnings(grtc_wire)

# grtc_bus_fuzz (fuzz/): hostile datagrams for every GRTC channel, seeded;
# grtc-bus-fuzz publishes them (fault injection), tests feed them to nodes.
add_library(grtc_bus_fuzz fuzz/src/bus_fuzzer.cc fuzz/src/recipes.cc fuzz/src/mutator.cc)
target_include_directories(grtc_bus_fuzz PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/include)
target_link_libraries(grtc_bus_fuzz PUBLIC grtc_bus)
grtc_warnings(grtc_bus_fuzz)

add_executable(grtc-bus-fuzz apps/grtc_bus_fuzz_main.cc)
target_link_libraries(grtc-bus-fuzz PRIVATE grtc_bus_fuzz CLI11::CLI11)
grtc_warnings(grtc-bus-fuzz)

# grtc-keygen OUT: a fresh lab key (auth.h), mode 0600.
add_executable(grtc-keygen apps/grtc_keygen_main.cc)
target_link_libraries(grtc-keygen PRIVATE grtc_bus CLI11::CLI11)
grtc_warnings(grtc-keygen)
