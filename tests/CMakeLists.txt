include(GoogleTest)

# Labels (ctest -L): unit (in one process, a few seconds at most; `ctest -L
# unit` is the quick check while editing), slow (in one process, many seconds
# of planning), system (several processes, or the whole system in one).
#
# One gtest binary per layer; tests mirror the source tree.
#   grtc_test(NAME SOURCES... [LABEL unit|system] [SLOW gtest-pattern...])
# SLOW: the binary's test cases labelled slow instead (gtest filter patterns).
function(grtc_test name)
  cmake_parse_arguments(T "" "LABEL" "SLOW" ${ARGN})
  if(NOT T_LABEL)
    set(T_LABEL unit)
  endif()
  add_executable(${name} ${T_UNPARSED_ARGUMENTS})
  target_link_libraries(${name} PRIVATE grtc_test_support GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE GRTC_SOURCE_DIR="${GRTC_SOURCE_DIR}")
  grtc_warnings(${name})
  if(T_SLOW)
    list(JOIN T_SLOW ":" slow)
    gtest_discover_tests(${name} TEST_FILTER "-${slow}" TEST_LIST ${name}_quick DISCOVERY_TIMEOUT 60
                         PROPERTIES TIMEOUT 300 LABELS ${T_LABEL})
    gtest_discover_tests(${name} TEST_FILTER "${slow}" TEST_LIST ${name}_slow DISCOVERY_TIMEOUT 60
                         PROPERTIES TIMEOUT 300 LABELS slow)
  else()
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300 LABELS ${T_LABEL})
  endif()
endfunction()

add_library(grtc_test_support STATIC support/test_scenes.cc)
target_include_directories(grtc_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(grtc_test_support PUBLIC grtc_sim)
grtc_warnings(grtc_test_support)

grtc_test(sim_tests
  simulator/physics_test.cc
  simulator/yaw_invariance_test.cc)
grtc_test(validity_tests simulator/validity_test.cc)
# Videos through the real ffmpeg, read back with ffprobe and ffmpeg.
grtc_test(video_tests simulator/video_test.cc)

grtc_test(planner_tests
  planner/rtc_planner_test.cc
  planner/plan_test.cc
  SLOW RtcPlanner.SameSeedSamePlan)
target_link_libraries(planner_tests PRIVATE grtc_planner)

grtc_test(heuristic_tests planner/heuristic_test.cc)
target_link_libraries(heuristic_tests PRIVATE grtc_planner)

add_executable(lcmtypes_tests lcm/lcmtypes_test.cc)
target_link_libraries(lcmtypes_tests PRIVATE grtc_lcmtypes GTest::gtest_main)
grtc_warnings(lcmtypes_tests)
gtest_discover_tests(lcmtypes_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS unit)

# Command-line behaviour of grtc-plan: exit codes and messages.
add_test(NAME grtc_plan_bad_input
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/grtc_plan_bad_input.sh $<TARGET_FILE:grtc-plan> ${GRTC_SOURCE_DIR})
add_test(NAME grtc_plan_easy
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/grtc_plan_easy.sh $<TARGET_FILE:grtc-plan> $<TARGET_FILE:grtc-scene> ${GRTC_SOURCE_DIR})
set_tests_properties(grtc_plan_bad_input grtc_plan_easy PROPERTIES TIMEOUT 300 LABELS unit)

grtc_test(scene_tests
  simulator/scene_test.cc)

# CLI exit codes, checked exactly: expect_exit.sh [--stderr REGEX] CODE cmd...
set(GRTC_EXPECT_EXIT sh ${CMAKE_CURRENT_SOURCE_DIR}/cli/expect_exit.sh)
set(GRTC_CLI_OUT ${CMAKE_CURRENT_BINARY_DIR}/cli_out)
file(MAKE_DIRECTORY ${GRTC_CLI_OUT})
function(grtc_cli_test name)
  add_test(NAME cli_${name} COMMAND ${GRTC_EXPECT_EXIT} ${ARGN})
  set_tests_properties(cli_${name} PROPERTIES TIMEOUT 60 LABELS unit)
endfunction()
set(scene_cli $<TARGET_FILE:grtc-scene>)
grtc_cli_test(scene_help 0 ${scene_cli} --help)
grtc_cli_test(scene_generate 0 ${scene_cli} generate --seed 3 --objects 12 --out ${GRTC_CLI_OUT}/seed3.xml)
grtc_cli_test(scene_render_png 0 ${scene_cli} render ${GRTC_SOURCE_DIR}/scenes/easy.xml --out ${GRTC_CLI_OUT}/easy.png)
grtc_cli_test(scene_render_svg 0 ${scene_cli} render ${GRTC_SOURCE_DIR}/scenes/bench/scene_01.xml --view shelf --out ${GRTC_CLI_OUT}/scene_01.svg)
grtc_cli_test(scene_no_subcommand 2 ${scene_cli})
grtc_cli_test(scene_bad_seed --stderr "^grtc-scene: .*seed" 2 ${scene_cli} generate --seed abc --out ${GRTC_CLI_OUT}/x.xml)
grtc_cli_test(scene_negative_seed --stderr "^grtc-scene: --seed: must not be negative" 2 ${scene_cli} generate --seed -3 --out ${GRTC_CLI_OUT}/x.xml)
grtc_cli_test(scene_too_many_objects --stderr "^grtc-scene: .*objects" 2 ${scene_cli} generate --seed 1 --objects 31 --out ${GRTC_CLI_OUT}/x.xml)
grtc_cli_test(scene_bad_yaw --stderr "^grtc-scene: --yaw" 2 ${scene_cli} generate --seed 1 --yaw diag --out ${GRTC_CLI_OUT}/x.xml)
grtc_cli_test(scene_spacing_too_small --stderr "^grtc-scene: --min-spacing" 2 ${scene_cli} generate --seed 1 --min-spacing 0.05 --out ${GRTC_CLI_OUT}/x.xml)
grtc_cli_test(scene_bad_robot_start --stderr "^grtc-scene: --robot-start" 2 ${scene_cli} generate --seed 1 --robot-start inside --out ${GRTC_CLI_OUT}/x.xml)
grtc_cli_test(scene_generate_realistic 0 ${scene_cli} generate --seed 5 --out ${GRTC_CLI_OUT}/realistic5.xml)
grtc_cli_test(scene_seed_and_easy 2 ${scene_cli} generate --seed 1 --easy --out ${GRTC_CLI_OUT}/x.xml)
grtc_cli_test(scene_missing_file --stderr "^grtc-scene: scene /nonexistent/scene.xml: cannot open" 2 ${scene_cli} render /nonexistent/scene.xml --out ${GRTC_CLI_OUT}/x.png)
grtc_cli_test(scene_bad_extension --stderr "^grtc-scene: .*'\\.jpg'" 2 ${scene_cli} render ${GRTC_SOURCE_DIR}/scenes/easy.xml --out ${GRTC_CLI_OUT}/x.jpg)
grtc_cli_test(scene_bad_plan --stderr "^grtc-scene: plan .*plan_without_states.json: field 'states'" 2 ${scene_cli} render ${GRTC_SOURCE_DIR}/scenes/easy.xml --plan ${CMAKE_CURRENT_SOURCE_DIR}/cli/plan_without_states.json --out ${GRTC_CLI_OUT}/x.png)

# Command-line behaviour of grtc-bench physics: a short run, and bad input.
set(bench_cli $<TARGET_FILE:grtc-bench>)
grtc_cli_test(bench_physics_short 0 ${bench_cli} physics --seconds 0.5 --repeats 1 --json)
grtc_cli_test(bench_physics_scene_file 0 ${bench_cli} physics --scene ${GRTC_SOURCE_DIR}/scenes/bench/scene_01.xml --seconds 0.5 --repeats 1)
grtc_cli_test(bench_no_subcommand 2 ${bench_cli})
grtc_cli_test(bench_bad_timestep 2 ${bench_cli} physics --timestep 1)
grtc_cli_test(bench_bad_plane_cylinder --stderr "--plane-cylinder: foo not in" 2 ${bench_cli} physics --plane-cylinder foo)
grtc_cli_test(bench_bad_yaw_draws --stderr "--yaw-draws" 2 ${bench_cli} physics --yaw-draws -1)
grtc_cli_test(bench_not_a_scene --stderr "^grtc-bench: scene .*: invalid MJCF" 2 ${bench_cli} physics --scene ${CMAKE_CURRENT_SOURCE_DIR}/cli/plan_without_states.json)

grtc_test(guided_tests planner/guided_session_test.cc
  SLOW GuidedSession.RecordedGuidanceSolvesWhatDirectPlanningCannot
  GuidedSession.MarginsKeepEveryExecutedStateClearAndTheGoalDeepInside GuidedSession.ScriptedPushThenReachSucceeds
  GuidedSession.RejectedActionsAreRecordedAndTheSessionGoesOn GuidedSession.ABoundedReachAttemptThatMissesGoesBackToTheSource)
target_link_libraries(guided_tests PRIVATE grtc_planner)
grtc_test(background_reach_tests planner/background_reach_test.cc
  SLOW BackgroundReach.APlanFoundBesidePreemptsTheActionBeingPlanned BackgroundReach.APushWaitsUntilTheReachBesideHadItsTime)
target_link_libraries(background_reach_tests PRIVATE grtc_planner)

# The experiment harness (grtc-bench run / report): the library in-process,
# its child processes through the real grtc-bench binary.
grtc_test(harness_tests bench/harness_test.cc bench/ompl_log_test.cc)
target_link_libraries(harness_tests PRIVATE grtc_bench)
target_compile_definitions(harness_tests PRIVATE GRTC_BENCH_EXE="$<TARGET_FILE:grtc-bench>")
add_dependencies(harness_tests grtc-bench)
add_test(NAME ompl_benchmark_database
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/bench/ompl_log_db_test.sh ${CMAKE_BINARY_DIR} ${GRTC_SOURCE_DIR})
set_tests_properties(ompl_benchmark_database PROPERTIES TIMEOUT 300 RESOURCE_LOCK system_cores LABELS system)
grtc_cli_test(bench_run_missing_scenes --stderr "^grtc-bench: --scenes: '/nonexistent' is not a directory" 2 ${bench_cli} run --scenes /nonexistent --out ${GRTC_CLI_OUT}/h)
grtc_cli_test(bench_run_no_scenes --stderr "^grtc-bench: --scenes: no .xml" 2 ${bench_cli} run --scenes ${CMAKE_CURRENT_SOURCE_DIR}/cli --out ${GRTC_CLI_OUT}/h)
grtc_cli_test(bench_run_unknown_approach --stderr "^grtc-bench: unknown approach 'nope'" 2 ${bench_cli} run --approaches rrt,nope --out ${GRTC_CLI_OUT}/h)
grtc_cli_test(bench_run_with_unknown_option --stderr "^grtc-bench: grtc-heuristic-with: unknown option 'foo'" 2 ${bench_cli} run --scenes ${GRTC_SOURCE_DIR}/scenes/bench_real --approaches grtc-heuristic-with:foo=1 --out ${GRTC_CLI_OUT}/h)
grtc_cli_test(bench_run_with_bad_value --stderr "^grtc-bench: grtc-heuristic-with: blocked_probe_sampling_s: 'x' is not a number" 2 ${bench_cli} run --scenes ${GRTC_SOURCE_DIR}/scenes/bench_real --approaches grtc-heuristic-with:short_blocked_probes=1+blocked_probe_sampling_s=x --out ${GRTC_CLI_OUT}/h)
grtc_cli_test(bench_run_with_out_of_range --stderr "^grtc-bench: blocked probe sampling time must be at least 0 s, got -1" 2 ${bench_cli} run --scenes ${GRTC_SOURCE_DIR}/scenes/bench_real --approaches grtc-heuristic-with:blocked_probe_sampling_s=-1 --out ${GRTC_CLI_OUT}/h)
grtc_cli_test(bench_run_zero_runs --stderr "^grtc-bench: --runs: must be at least 1" 2 ${bench_cli} run --runs 0 --out ${GRTC_CLI_OUT}/h)
grtc_cli_test(bench_run_bad_time_limit --stderr "^grtc-bench: --time-limit" 2 ${bench_cli} run --time-limit -5 --out ${GRTC_CLI_OUT}/h)
grtc_cli_test(bench_run_bad_push_limit --stderr "^grtc-bench: --push-time-limit" 2 ${bench_cli} run --push-time-limit 0 --out ${GRTC_CLI_OUT}/h)
grtc_cli_test(bench_run_zero_jobs --stderr "^grtc-bench: --jobs: must be at least 1" 2 ${bench_cli} run --jobs 0 --out ${GRTC_CLI_OUT}/h)
grtc_cli_test(bench_run_bad_profile --stderr "^grtc-bench: --profile: unknown profile 'slow'" 2 ${bench_cli} run --profile slow --out ${GRTC_CLI_OUT}/h)
grtc_cli_test(bench_run_no_out 2 ${bench_cli} run)
grtc_cli_test(bench_report_missing --stderr "^grtc-bench: .*results.jsonl: no such file" 2 ${bench_cli} report /nonexistent)

# KPIECE alone on a cluttered bench scene, seed 1 (about 5 s; KPIECE's tree is
# deterministic per code version: a planner change can move it).
add_test(NAME kpiece_scene_03_solves
  COMMAND $<TARGET_FILE:grtc-plan> --scene ${GRTC_SOURCE_DIR}/scenes/bench/scene_03.xml --planner kpiece
          --seed 1 --time-limit 60)
set_tests_properties(kpiece_scene_03_solves PROPERTIES TIMEOUT 120 LABELS slow)
# The demo's session (scripts/demo.sh: heuristic, scene_05, seed 1) must keep
# succeeding; with one worker per subproblem the system plans exactly what
# grtc-guide plans in-process, so this checks it without the processes.
add_test(NAME demo_session_succeeds
  COMMAND $<TARGET_FILE:grtc-guide> --scene ${GRTC_SOURCE_DIR}/scenes/bench/scene_05.xml --source heuristic
          --seed 1 --time-limit 60 --push-time-limit 10)
set_tests_properties(demo_session_succeeds PROPERTIES TIMEOUT 120 LABELS slow)

# grtc-guide: bad input exits 2 with one line naming the problem.
set(guide_cli $<TARGET_FILE:grtc-guide>)
set(easy ${GRTC_SOURCE_DIR}/scenes/easy.xml)
grtc_cli_test(guide_unknown_source --stderr "^grtc-guide: unknown action source 'oracle'" 2
  ${guide_cli} --scene ${easy} --source oracle --time-limit 5)
grtc_cli_test(guide_with_negative_push_limit --stderr "^grtc-guide: approach and push limits must be at least 0 s .0: none., got 5 and -2" 2
  ${guide_cli} --scene ${easy} --with push_limit_s=-2 --time-limit 5)
grtc_cli_test(guide_with_unknown_option --stderr "^grtc-guide: --with: unknown option 'foo'" 2
  ${guide_cli} --scene ${easy} --with foo=1 --time-limit 5)
grtc_cli_test(guide_with_bad_value --stderr "^grtc-guide: --with: via_front_lines: 'x' is not a number" 2
  ${guide_cli} --scene ${easy} --with remembered_lines=2+via_front_lines=x --time-limit 5)
grtc_cli_test(guide_missing_action_file --stderr "^grtc-guide: action file /nonexistent/a.jsonl: cannot open" 2
  ${guide_cli} --scene ${easy} --source scripted:/nonexistent/a.jsonl --time-limit 5)
grtc_cli_test(guide_malformed_action_file --stderr "^grtc-guide: action file .*actions_missing_xy.jsonl:1: field 'x'" 2
  ${guide_cli} --scene ${easy} --source scripted:${CMAKE_CURRENT_SOURCE_DIR}/cli/actions_missing_xy.jsonl --time-limit 5)
grtc_cli_test(guide_bad_time_limit --stderr "^grtc-guide: overall time limit must be a positive number" 2
  ${guide_cli} --scene ${easy} --source heuristic --time-limit -3)
grtc_cli_test(guide_bad_reach_probe --stderr "^grtc-guide: reach probe time must be at least 0 s, got -1" 2
  ${guide_cli} --scene ${easy} --source heuristic --reach-probe -1)
grtc_cli_test(guide_missing_scene --stderr "^grtc-guide: scene /nonexistent.xml: cannot open" 2
  ${guide_cli} --scene /nonexistent.xml --source heuristic)
grtc_cli_test(guide_reaches_easy 0
  ${guide_cli} --scene ${easy} --source heuristic --time-limit 60)
grtc_cli_test(bench_reach_beside_bad_scenes --stderr "^bench_reach_beside.sh: --scenes: '/nonexistent' is not a directory" 2
  ${GRTC_SOURCE_DIR}/scripts/bench_reach_beside.sh --scenes /nonexistent)
grtc_cli_test(bench_reach_beside_bad_variant --stderr "^bench_reach_beside.sh: unknown variant 'fast'" 2
  ${GRTC_SOURCE_DIR}/scripts/bench_reach_beside.sh --variants beside,fast)
grtc_cli_test(guide_reaches_easy_beside 0
  ${guide_cli} --scene ${easy} --source heuristic --time-limit 60 --background-reach)

# The planning worker on an in-process memq bus (planner/worker).
grtc_test(worker_tests planner/worker_test.cc planner/worker_clock_test.cc)
target_link_libraries(worker_tests PRIVATE grtc_worker)

# The transports, the typed bus (headers, defensive decoding, counts), the
# fuzzer, the executors' endpoint of the execution protocol on a fake clock.
grtc_test(bus_tests lcm/bus_test.cc lcm/raw_bus_test.cc lcm/bus_fuzzer_test.cc lcm/wire_strings_test.cc
  lcm/exec_endpoint_test.cc lcm/convert_action_test.cc)
target_link_libraries(bus_tests PRIVATE grtc_wire grtc_bus_fuzz)
# The lab key: signing, checking, the window, the e-stop exception, key files.
grtc_test(auth_tests lcm/auth_test.cc)
target_link_libraries(auth_tests PRIVATE grtc_bus grtc_bus_fuzz)
grtc_test(common_tests common/clock_test.cc)
target_link_libraries(common_tests PRIVATE grtc_common)

# grtc-replay's library: hand-written logs, replanning, garbage.
grtc_test(replay_tests planner/replay_test.cc)
target_link_libraries(replay_tests PRIVATE grtc_replay)

# The state server (grtc-sim) in-process on one shared memq:// bus.
grtc_test(sim_server_tests simulator/sim_server_test.cc simulator/sim_server_clock_test.cc)
target_link_libraries(sim_server_tests PRIVATE grtc_sim_server)
set(sim_cli $<TARGET_FILE:grtc-sim>)
grtc_cli_test(sim_help 0 ${sim_cli} --help)
grtc_cli_test(sim_missing_scene --stderr "^grtc-sim: scene /nonexistent.xml: cannot open" 2 ${sim_cli} --scene /nonexistent.xml)
grtc_cli_test(sim_not_a_scene --stderr "^grtc-sim: scene .*: invalid MJCF" 2
  ${sim_cli} --scene ${CMAKE_CURRENT_SOURCE_DIR}/cli/plan_without_states.json)
grtc_cli_test(sim_bad_pace --stderr "^grtc-sim: --pace: must be a non-negative number" 2
  ${sim_cli} --scene ${GRTC_SOURCE_DIR}/scenes/easy.xml --pace -1)

# grtc-replay and grtc-bus-fuzz on the command line: exit codes and messages.
set(replay_cli $<TARGET_FILE:grtc-replay>)
set(fuzz_cli $<TARGET_FILE:grtc-bus-fuzz>)
grtc_cli_test(replay_missing_log --stderr "^grtc-replay: log /nonexistent/x.lcm: no such file" 2 ${replay_cli} /nonexistent/x.lcm)
grtc_cli_test(replay_not_a_log --stderr "^grtc-replay: log .*: no LCM events" 2 ${replay_cli} ${GRTC_SOURCE_DIR}/scenes/easy.xml)
grtc_cli_test(replay_no_log 2 ${replay_cli})
grtc_cli_test(replay_two_logs_without_table --stderr "^grtc-replay: 2 logs given: give one log, or --table" 2
  ${replay_cli} ${GRTC_SOURCE_DIR}/scenes/easy.xml ${GRTC_SOURCE_DIR}/scenes/easy.xml)
grtc_cli_test(replay_table_missing_log --stderr "^grtc-replay: log /nonexistent/x.lcm: no such file" 2
  ${replay_cli} --table /nonexistent/x.lcm)
grtc_cli_test(replay_table_not_a_log 1 ${replay_cli} --table ${GRTC_SOURCE_DIR}/scenes/easy.xml)
grtc_cli_test(replay_missing_key --stderr "^grtc-replay: lab key /nonexistent/k: cannot open" 2
  ${replay_cli} --key /nonexistent/k ${GRTC_SOURCE_DIR}/scenes/easy.xml)
grtc_cli_test(replay_key_with_table --stderr "^grtc-replay: --key: not with --table or --video" 2
  ${replay_cli} --table --key /nonexistent/k ${GRTC_SOURCE_DIR}/scenes/easy.xml)
grtc_cli_test(replay_table_bad_by --stderr "^grtc-replay: --by: unknown grouping 'worker'" 2
  ${replay_cli} --table --by worker ${GRTC_SOURCE_DIR}/scenes/easy.xml)
grtc_cli_test(replay_table_with_replan --stderr "^grtc-replay: --table: cannot be combined" 2
  ${replay_cli} --table --replan ${GRTC_SOURCE_DIR}/scenes/easy.xml)
grtc_cli_test(bus_fuzz_memq 0 ${fuzz_cli} --lcm-url memq:// --count 600 --rate 100000)
grtc_cli_test(bus_fuzz_unknown_channel --stderr "^grtc-bus-fuzz: --channels: 'NOPE' matches no GRTC channel" 2
  ${fuzz_cli} --lcm-url memq:// --channels NOPE)
grtc_cli_test(bus_fuzz_bad_rate --stderr "^grtc-bus-fuzz: --rate must be a positive number" 2
  ${fuzz_cli} --lcm-url memq:// --rate 0)
# The lab key on the command line (docs/distributed.md, "The lab key").
set(keygen_cli $<TARGET_FILE:grtc-keygen>)
grtc_cli_test(keygen_new 0 ${keygen_cli} --force ${GRTC_CLI_OUT}/lab.key)
grtc_cli_test(keygen_existing --stderr "^grtc-keygen: lab key .*easy.xml: cannot create \\(File exists" 2
  ${keygen_cli} ${GRTC_SOURCE_DIR}/scenes/easy.xml)
grtc_cli_test(estop_missing_key --stderr "^grtc-estop: lab key /nonexistent/lab.key: cannot open" 2
  $<TARGET_FILE:grtc-estop> engage --key /nonexistent/lab.key --lcm-url memq://)
grtc_cli_test(bus_fuzz_key_mode --stderr "^grtc-bus-fuzz: lab key .*easy.xml: mode 0[0-7]+, must be 0600 or stricter" 2
  ${fuzz_cli} --lcm-url memq:// --key ${GRTC_SOURCE_DIR}/scenes/easy.xml)
grtc_cli_test(bus_fuzz_mutate_channels --stderr "^grtc-bus-fuzz: --channels: not with --mutate" 2
  ${fuzz_cli} --lcm-url memq:// --mutate --channels GRTC_SCENE)

# The whole system as separate processes on a udpm bus of its own port per
# test (the script adds a loopback multicast route where there is none).
set(system_port 7761)
foreach(mode session kill-worker fuzz restart bridge auth)
  add_test(NAME system_${mode}
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/system/lcm_system_test.sh ${mode} ${CMAKE_BINARY_DIR} ${GRTC_SOURCE_DIR} ${system_port})
  set_tests_properties(system_${mode} PROPERTIES TIMEOUT 300 RESOURCE_LOCK system_cores LABELS system)
  math(EXPR system_port "${system_port} + 1")
endforeach()
# A session with 10 % random loss of UDP packets and IP fragments, in a network
# namespace of its own (scripts/lossy_netns.sh; skipped without root or nft).
add_test(NAME system_loss
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/system/loss_system_test.sh ${CMAKE_BINARY_DIR} ${GRTC_SOURCE_DIR} 7767)
set_tests_properties(system_loss PROPERTIES TIMEOUT 60 SKIP_RETURN_CODE 77 RESOURCE_LOCK system_cores LABELS system)

# The system across the hosts of a lab of network namespaces (scripts/lab.sh), links
# impaired (tests/system/lab_test.sh; skipped, exit 77, without root or nftables).
set(lab_port 7771)
foreach(mode links clean lossy cut-worker cut-robot)
  add_test(NAME lab_${mode}
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/system/lab_test.sh ${mode} ${CMAKE_BINARY_DIR} ${GRTC_SOURCE_DIR} ${lab_port})
  set_tests_properties(lab_${mode} PROPERTIES TIMEOUT 150 RESOURCE_LOCK system_cores LABELS system SKIP_RETURN_CODE 77)
  math(EXPR lab_port "${lab_port} + 1")
endforeach()

# The coordinator's parts and the coordinator on a MemoryBus and a FakeClock.
grtc_test(coordinator_tests
  coordinator/coordinator_test.cc
  coordinator/remote_execution_test.cc
  coordinator/remote_solve_test.cc
  coordinator/worker_registry_test.cc
  LABEL unit)
target_link_libraries(coordinator_tests PRIVATE grtc_coordinator)

# The coordinator on the command line.
set(coord_cli $<TARGET_FILE:grtc-coordinator>)
grtc_cli_test(coordinator_help 0 ${coord_cli} --help)
grtc_cli_test(coordinator_bad_race --stderr "^grtc-coordinator: race must be 1..16" 2 ${coord_cli} --race 0 --lcm-url memq://)
grtc_cli_test(coordinator_bad_reach_probe --stderr "^grtc-coordinator: reach probe time must be at least 0 s, got -1" 2 ${coord_cli} --reach-probe -1 --lcm-url memq://)
grtc_cli_test(coordinator_bad_source --stderr "^grtc-coordinator: .*source" 2 ${coord_cli} --source nope --lcm-url memq://)
grtc_cli_test(coordinator_no_system 4 ${coord_cli} --lcm-url memq:// --wait 0.5 --log-dir ${GRTC_CLI_OUT})
grtc_cli_test(coordinator_bad_clearance --stderr "^grtc-coordinator: shelf clearance must be in \\[0, 0.05\\] m, got 0.2" 2 ${coord_cli} --shelf-clearance 0.2 --lcm-url memq://)
grtc_cli_test(coordinator_bad_grasp_margin --stderr "^grtc-coordinator: grasp depth margin must be in" 2 ${coord_cli} --executor bridge --grasp-margin -0.01 --lcm-url memq://)
grtc_cli_test(coordinator_bad_time_limit --stderr "^grtc-coordinator: overall time limit" 2 ${coord_cli} --time-limit 0 --lcm-url memq://)

# The whole system in one process: state server, two workers and a coordinator
# on one shared memq:// bus, driven from the test's loop.
grtc_test(inprocess_system_tests system/inprocess_system_test.cc LABEL system)
target_link_libraries(inprocess_system_tests PRIVATE grtc_sim_server grtc_worker grtc_coordinator grtc_replay)
# Table I rows (grtc-replay --table) from the logs of two real console
# sessions and a cut copy; the real grtc-replay on them.
grtc_test(session_table_tests system/session_table_test.cc LABEL system)
target_link_libraries(session_table_tests PRIVATE grtc_sim_server grtc_worker grtc_coordinator grtc_replay)
target_compile_definitions(session_table_tests PRIVATE GRTC_REPLAY_EXE="$<TARGET_FILE:grtc-replay>")
add_dependencies(session_table_tests grtc-replay)
# grtc-replay --video on the log of a real session (the library and the binary).
grtc_test(session_video_tests system/session_video_test.cc LABEL system)
target_link_libraries(session_video_tests PRIVATE grtc_sim_server grtc_worker grtc_coordinator grtc_replay)
target_compile_definitions(session_video_tests PRIVATE GRTC_REPLAY_EXE="$<TARGET_FILE:grtc-replay>")
add_dependencies(session_video_tests grtc-replay)
grtc_cli_test(coordinator_bad_sample_only --stderr "^grtc-coordinator: .*unknown phase 'grasp'" 2
  ${coord_cli} --sample-only push,grasp --lcm-url memq://)

# The operator console: model and map without a terminal; the real console in
# tmux against a real system (udpm port 7790).
grtc_test(console_tests console/console_model_test.cc console/map_view_test.cc console/console_node_test.cc
  console/change_report_test.cc)
target_link_libraries(console_tests PRIVATE grtc_console)
add_test(NAME console_e2e
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/console/console_e2e.sh ${CMAKE_BINARY_DIR} ${GRTC_SOURCE_DIR} 7790)
set_tests_properties(console_e2e PROPERTIES TIMEOUT 300 RESOURCE_LOCK system_cores LABELS system)
set(console_cli $<TARGET_FILE:grtc-console>)
grtc_cli_test(console_help 0 ${console_cli} --help)
grtc_cli_test(console_bad_flag 2 ${console_cli} --no-such-flag)
grtc_cli_test(console_missing_script --stderr "^grtc-console: --script /nonexistent/x.txt: cannot open" 2
  ${console_cli} --lcm-url memq:// --script /nonexistent/x.txt)
grtc_cli_test(console_bad_wait --stderr "^grtc-console: .*bad_script.txt:2: wait: timeout '0.1x'" 2
  ${console_cli} --lcm-url memq:// --script ${CMAKE_CURRENT_SOURCE_DIR}/console/bad_script.txt)
grtc_cli_test(console_unknown_command --stderr "^grtc-console: .*unknown_command.txt:2: rejected: unknown command 'frobnicate'" 2
  ${console_cli} --lcm-url memq:// --script ${CMAKE_CURRENT_SOURCE_DIR}/console/unknown_command.txt)
grtc_cli_test(console_wait_times_out 1 ${console_cli} --lcm-url memq:// --script ${CMAKE_CURRENT_SOURCE_DIR}/console/wait_timeout.txt)

# The worker on the command line.
set(worker_cli $<TARGET_FILE:grtc-worker>)
grtc_cli_test(worker_bad_heartbeat --stderr "^grtc-worker: --heartbeat-hz must be a positive number" 2
  ${worker_cli} --heartbeat-hz 0 --lcm-url memq://)
grtc_cli_test(worker_bad_url --stderr "^grtc-worker: LCM url 'udpm://999.1.1.1:1\\?ttl=0': '999.1.1.1' is not a multicast address" 2
  ${worker_cli} --lcm-url udpm://999.1.1.1:1?ttl=0)

# The robot bridge's stand-in real world (robot_bridge/, docs/real_world.md):
# perturbed MuJoCo physics against the planner's own, bench scenes included.
grtc_test(real_world_tests bridge/real_world_test.cc)
target_link_libraries(real_world_tests PRIVATE grtc_real_world)

# The robot bridge: safety, observed states, the bridge on a memq bus.
grtc_test(bridge_tests bridge/bridge_test.cc bridge/bridge_clock_test.cc)
target_link_libraries(bridge_tests PRIVATE grtc_bridge grtc_sim_server grtc_robot_sim)
# The reference robot driver (grtc-robot-sim's library) on a fake clock.
grtc_test(robot_sim_tests bridge/robot_sim_driver_test.cc)
target_link_libraries(robot_sim_tests PRIVATE grtc_robot_sim)
set(bridge_cli $<TARGET_FILE:grtc-bridge>)
grtc_cli_test(bridge_help 0 ${bridge_cli} --help)
grtc_cli_test(bridge_bad_backend --stderr "^grtc-bridge: --backend: 'robot' is neither" 2 ${bridge_cli} --backend robot --lcm-url memq://)
grtc_cli_test(bridge_bad_preset --stderr "^grtc-bridge: --perturbation: unknown preset 'wild'" 2 ${bridge_cli} --perturbation wild --lcm-url memq://)
grtc_cli_test(bridge_negative_deviation --stderr "^grtc-bridge: --deviation-limit: must be a non-negative" 2 ${bridge_cli} --deviation-limit -1 --lcm-url memq://)
grtc_cli_test(bridge_short_workspace --stderr "^grtc-bridge: --workspace: 3 numbers, expected 4" 2 ${bridge_cli} --workspace 1,2,3 --lcm-url memq://)
grtc_cli_test(bridge_empty_workspace --stderr "^grtc-bridge: --workspace: 1,0,0,1 is not a rectangle" 2 ${bridge_cli} --workspace 1,0,0,1 --lcm-url memq://)
grtc_cli_test(bridge_zero_tick --stderr "^grtc-bridge: --tick must be a positive number" 2 ${bridge_cli} --tick 0 --lcm-url memq://)
grtc_cli_test(estop_bad_command --stderr "^grtc-estop: command: halt not in" 2 $<TARGET_FILE:grtc-estop> halt --lcm-url memq://)
grtc_cli_test(estop_engage_memq 0 $<TARGET_FILE:grtc-estop> engage --reason test --lcm-url memq://)
grtc_cli_test(sim_bad_executor --stderr "^grtc-sim: --executor: 'robot' is neither" 2 ${sim_cli} --scene ${GRTC_SOURCE_DIR}/scenes/easy.xml --executor robot --lcm-url memq://)
grtc_cli_test(coordinator_bad_executor --stderr "^grtc-coordinator: --executor: 'robot' is neither" 2 ${coord_cli} --executor robot --lcm-url memq://)

# --- grtc-bridge --backend lcm end to end, against grtc-robot-sim -----------
# The reference driver (robot_bridge/src/robot_sim_driver.cc,
# docs/robot_driver.md) as the robot: a session executed through it, and its
# watchdog stopping the base when the bridge is frozen (udpm port 7850).
add_test(NAME bridge_lcm_backend
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/system/bridge_lcm_backend_test.sh ${GRTC_SOURCE_DIR} 7850
          $<TARGET_FILE:grtc-sim> $<TARGET_FILE:grtc-worker> $<TARGET_FILE:grtc-coordinator>
          $<TARGET_FILE:grtc-bridge> $<TARGET_FILE:grtc-robot-sim>)
set_tests_properties(bridge_lcm_backend PROPERTIES TIMEOUT 120 RESOURCE_LOCK system_cores LABELS system)
set(robot_sim_cli $<TARGET_FILE:grtc-robot-sim>)
grtc_cli_test(robot_sim_help 0 ${robot_sim_cli} --help)
grtc_cli_test(robot_sim_no_scene 2 ${robot_sim_cli} --lcm-url memq://)
grtc_cli_test(robot_sim_missing_scene --stderr "^grtc-robot-sim: --scene /nonexistent.xml: cannot open" 2
  ${robot_sim_cli} --scene /nonexistent.xml --lcm-url memq://)
grtc_cli_test(robot_sim_not_a_scene --stderr "^grtc-robot-sim: scene .*: invalid MJCF" 2
  ${robot_sim_cli} --scene ${CMAKE_CURRENT_SOURCE_DIR}/cli/plan_without_states.json --lcm-url memq://)
grtc_cli_test(robot_sim_bad_perturbation --stderr "^grtc-robot-sim: --perturbation: unknown preset 'wild'" 2
  ${robot_sim_cli} --scene ${GRTC_SOURCE_DIR}/scenes/easy.xml --perturbation wild --lcm-url memq://)
grtc_cli_test(robot_sim_bad_mocap_rate --stderr "^grtc-robot-sim: --mocap-rate must be a positive number" 2
  ${robot_sim_cli} --scene ${GRTC_SOURCE_DIR}/scenes/easy.xml --mocap-rate 0 --lcm-url memq://)
grtc_cli_test(robot_sim_bad_timeout --stderr "^grtc-robot-sim: --command-timeout must be a positive number" 2
  ${robot_sim_cli} --scene ${GRTC_SOURCE_DIR}/scenes/easy.xml --command-timeout -1 --lcm-url memq://)
# --- end grtc-robot-sim tests ------------------------------------------------

# Architecture rules (issue 13): the layers in the link graph, the clock
# interface, the 500-line limit in the process libraries, every message type
# documented and in lcm-spy's sample log.
add_test(NAME architecture_links COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/architecture/check_rules.sh ${GRTC_SOURCE_DIR} links)
set_tests_properties(architecture_links PROPERTIES TIMEOUT 120 LABELS unit)
add_test(NAME architecture_lines_and_clock
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/architecture/check_rules.sh ${GRTC_SOURCE_DIR} lines clock messages)
set_tests_properties(architecture_lines_and_clock PROPERTIES TIMEOUT 60 LABELS unit)

# The 3D view (simulator/render3d, simulator/viewer; docs/scenes.md "3D pictures"):
# frames on a headless GL context, grtc-scene render --view 3d with both
# back-ends and without a GL context, grtc-viewer under Xvfb against a session.
grtc_test(render3d_tests render3d/view3d_test.cc render3d/video3d_test.cc)
target_link_libraries(render3d_tests PRIVATE grtc_render3d)
add_executable(png_probe render3d/png_probe.cc)
target_link_libraries(png_probe PRIVATE PkgConfig::CAIRO)
add_test(NAME render3d_cli COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/render3d/render3d_cli.sh ${CMAKE_BINARY_DIR} ${GRTC_SOURCE_DIR})
set_tests_properties(render3d_cli PROPERTIES TIMEOUT 120 LABELS unit)
add_test(NAME viewer_xvfb
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/render3d/viewer_xvfb_test.sh ${CMAKE_BINARY_DIR} ${GRTC_SOURCE_DIR} 7795)
set_tests_properties(viewer_xvfb PROPERTIES TIMEOUT 300 RESOURCE_LOCK system_cores LABELS system)
# The lab's impairing relay: its configuration and its schedule (tools/impair_relay).
add_executable(impairer_tests tools/impairer_test.cc)
target_link_libraries(impairer_tests PRIVATE grtc_impair GTest::gtest_main)
grtc_warnings(impairer_tests)
gtest_discover_tests(impairer_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS unit)

# The message types as Java classes (grtc_msgs.jar, lcmtypes/java; lcm-spy):
# a real session's log and one signed message of every type, each decoded
# through the jar and re-encoded byte for byte (udpm port 7860). Without a
# JDK or lcm.jar the jar is not built and the test reports itself skipped.
add_executable(spy_sample_log tools/spy_sample_log.cc)
target_link_libraries(spy_sample_log PRIVATE grtc_bus CLI11::CLI11)
grtc_warnings(spy_sample_log)
set(spy_check_classes "")
if(GRTC_MSGS_JAR)
  set(spy_check_dir "${CMAKE_CURRENT_BINARY_DIR}/java-check")
  set(spy_check_classes "${spy_check_dir}")
  add_custom_command(
    OUTPUT "${spy_check_dir}/GrtcLogCheck.class"
    COMMAND ${CMAKE_COMMAND} -E make_directory "${spy_check_dir}"
    COMMAND ${Java_JAVAC_EXECUTABLE} -encoding UTF-8 -cp "${GRTC_MSGS_JAR}:${GRTC_LCM_JAR}" -d "${spy_check_dir}"
            ${CMAKE_CURRENT_SOURCE_DIR}/tools/java/GrtcLogCheck.java
    DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tools/java/GrtcLogCheck.java grtc_msgs_jar
    COMMENT "javac: GrtcLogCheck (tests of grtc_msgs.jar)"
    VERBATIM)
  add_custom_target(spy_log_check ALL DEPENDS "${spy_check_dir}/GrtcLogCheck.class")
endif()
add_test(NAME spy_types
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/tools/spy_types_test.sh ${CMAKE_BINARY_DIR} ${GRTC_SOURCE_DIR} 7860
          "${GRTC_MSGS_JAR}" "${GRTC_LCM_JAR}" "${spy_check_classes}")
set_tests_properties(spy_types PROPERTIES TIMEOUT 120 RESOURCE_LOCK system_cores LABELS system SKIP_RETURN_CODE 77)
