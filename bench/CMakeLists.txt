# grtc-bench: the measurements behind BENCHMARKS.md. The library holds the
# measurements (tests and other tools can drive them); main.cc only wires the
# subcommands. Add a subcommand: its sources here, its add*Command in commands.h.
add_library(grtc_bench STATIC
  bench_scenes.cc
  physics_bench.cc
  physics_command.cc
  model_overrides.cc
  propagation_bench.cc
  propagation_command.cc
  approaches.cc
  guided_approaches.cc
  results_file.cc
  worker_pool.cc
  harness_progress.cc
  harness_run.cc
  ompl_log.cc
  run_command.cc
  harness_report.cc
  figure.cc
  report_command.cc)
target_include_directories(grtc_bench PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(grtc_bench PRIVATE GRTC_SOURCE_DIR="${GRTC_SOURCE_DIR}")
target_link_libraries(grtc_bench PUBLIC grtc_sim grtc_planner CLI11::CLI11 nlohmann_json::nlohmann_json fmt::fmt)
target_link_libraries(grtc_bench PRIVATE PkgConfig::CAIRO)  # the report's figure
grtc_warnings(grtc_bench)

add_executable(grtc-bench main.cc)
target_link_libraries(grtc-bench PRIVATE grtc_bench)
grtc_warnings(grtc-bench)
