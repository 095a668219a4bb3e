# Tools around the system, not part of it.
#   grtc-impair-relay (impair_relay/): the lab's multicast relay with per-link delay, jitter,
#   duplication and reordering (scripts/lab.sh; docs/distributed.md, "A lab on one machine").
add_library(grtc_impair STATIC impair_relay/src/impairer.cc)
target_include_directories(grtc_impair PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/impair_relay/include)
target_link_libraries(grtc_impair PUBLIC grtc_common fmt::fmt)
grtc_warnings(grtc_impair)

add_executable(grtc-impair-relay impair_relay/src/impair_relay_main.cc)
target_link_libraries(grtc-impair-relay PRIVATE grtc_impair CLI11::CLI11)
grtc_warnings(grtc-impair-relay)

# grtc-lab-probe: numbered, timestamped datagrams across a lab; counts and delays.
add_executable(grtc-lab-probe impair_relay/src/lab_probe_main.cc)
target_link_libraries(grtc-lab-probe PRIVATE grtc_common fmt::fmt CLI11::CLI11)
grtc_warnings(grtc-lab-probe)
