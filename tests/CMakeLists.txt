include(GoogleTest)

# One gtest binary per layer; tests mirror the source tree.
function(grtc_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE grtc_test_support GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE GRTC_SOURCE_DIR="${GRTC_SOURCE_DIR}")
  grtc_warnings(${name})
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
endfunction()

add_library(grtc_test_support STATIC support/test_scenes.cc)
target_include_directories(grtc_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(grtc_test_support PUBLIC grtc_sim)
grtc_warnings(grtc_test_support)

grtc_test(sim_tests
  simulator/physics_test.cc)
