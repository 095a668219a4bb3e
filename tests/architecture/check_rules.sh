#!/usr/bin/env bash
# Architecture rules that must not erode (issue 13; DEVELOPERS.md, "Layers"):
#   1. no source file over 500 lines in the process libraries;
#   2. the process libraries read time only through the clock interface
#      (grtc/common/clock.h): no std::chrono clock's now(), no msg::nowUtime();
#   3. the link graph (cmake --graphviz of a fresh configure): grtc-estop and
#      grtc_bridge_safety depend on neither OMPL, MuJoCo nor grtc_planner, and
#      grtc_bus on nothing of the planner or the physics; the physics, the
#      planning core and the nodes that do not draw link no GL (grtc_render3d,
#      grtc_viewer, GLFW: only grtc-scene, grtc-replay, the console and
#      grtc-viewer draw);
#   4. every message type (lcmtypes/*.lcm but header_t) has a row in the
#      channel table and a section of its own in lcmtypes/README.md, and a
#      message in tests/tools/spy_sample_log.cc (so lcm-spy's test decodes it).
# Usage: check_rules.sh SOURCE_DIR [lines|clock|links|messages]...  (default: all four)
set -u
src=${1:?usage: check_rules.sh SOURCE_DIR [lines|clock|links|messages]...}
shift
checks=${*:-lines clock links messages}
cd "$src" || exit 2
# The libraries of the processes (nodes and their bus); mains and the
# planning core are not in this list.
process_dirs=(messaging/bus messaging/wire messaging/fuzz planner/coordinator planner/worker planner/replay
              simulator/server simulator/viewer robot_bridge/src robot_bridge/include operator_console/src operator_console/include)
failed=0

for check in $checks; do
  case $check in
    lines)
      while read -r n f; do
        [ "$f" = total ] && continue
        if [ "$n" -gt 500 ]; then echo "check_rules: $f: $n lines (at most 500 in a process library)"; failed=1; fi
      done < <(find "${process_dirs[@]}" -name '*.cc' -o -name '*.h' | xargs wc -l)
      ;;
    clock)
      # nowUtime() itself is defined over systemClock() in messaging/bus/src/bus.cc.
      # An alias (using Clock = std::chrono::steady_clock) would hide a now().
      hits=$(grep -rnE '_clock::now|= *std::chrono::(steady|system|high_resolution)_clock *;|nowUtime\(' "${process_dirs[@]}" \
             | grep -vE '^messaging/bus/(src/bus\.cc|include/grtc/messaging/bus\.h):')
      if [ -n "$hits" ]; then
        echo "check_rules: the system clock read outside the clock interface (use the node's Clock):"
        echo "$hits"
        failed=1
      fi
      ;;
    links)
      tmp=$(mktemp -d)
      trap 'rm -rf "$tmp"' EXIT
      if ! cmake -S "$src" -B "$tmp/build" -DCMAKE_BUILD_TYPE=Release --graphviz="$tmp/graph/g.dot" > "$tmp/configure.log" 2>&1; then
        echo "check_rules: configuring for the link graph failed:"; tail -20 "$tmp/configure.log"; exit 1
      fi
      for target in ${GRTC_LAYER_TARGETS:-grtc-estop grtc_bridge_safety grtc_bus}; do
        dot="$tmp/graph/g.dot.$target"
        [ -f "$dot" ] || { echo "check_rules: no link graph for $target"; failed=1; continue; }
        # The labels of every node reachable from the target.
        deps=$(grep -oE 'label = "[^"]+"' "$dot" | sed 's/label = "//; s/"$//; s/\\n.*//' | sort -u)
        bad=$(echo "$deps" | grep -iE '^(grtc_planner|grtc_sim|grtc_wire)$|ompl|mujoco')
        if [ -n "$bad" ]; then
          echo "check_rules: $target depends on $(echo $bad) (its link graph: $(echo $deps))"
          failed=1
        fi
      done
      for target in ${GRTC_NO_GL_TARGETS:-grtc_sim grtc_planner grtc_sim_server grtc_worker grtc_coordinator grtc_bridge grtc-sim grtc-worker grtc-coordinator grtc-bridge}; do
        dot="$tmp/graph/g.dot.$target"
        [ -f "$dot" ] || { echo "check_rules: no link graph for $target"; failed=1; continue; }
        deps=$(grep -oE 'label = "[^"]+"' "$dot" | sed 's/label = "//; s/"$//; s/\\n.*//' | sort -u)
        bad=$(echo "$deps" | grep -iE '^(grtc_render3d|grtc_viewer)$|glfw|opengl|libGL|EGL|OSMesa')
        if [ -n "$bad" ]; then
          echo "check_rules: $target links GL: $(echo $bad) (its link graph: $(echo $deps))"
          failed=1
        fi
      done
      ;;
    messages)
      for f in lcmtypes/*.lcm; do
        t=$(basename "$f" .lcm)
        [ "$t" = header_t ] && continue
        grep -q "^| \`GRTC_[A-Z_]*\`.* | \`$t\` |" lcmtypes/README.md ||
          { echo "check_rules: $t: no row in the channel table of lcmtypes/README.md"; failed=1; }
        grep -q "^### \`$t\`" lcmtypes/README.md ||
          { echo "check_rules: $t: no section '### \`$t\`' in lcmtypes/README.md"; failed=1; }
        grep -q "\b$t\b" tests/tools/spy_sample_log.cc ||
          { echo "check_rules: $t: no message in tests/tools/spy_sample_log.cc"; failed=1; }
      done
      ;;
    *) echo "check_rules: unknown check '$check' (lines, clock, links, messages)"; exit 2 ;;
  esac
done
[ $failed -eq 0 ] && echo "check_rules: $checks: ok"
exit $failed
