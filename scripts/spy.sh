#!/usr/bin/env bash
# lcm-spy on the GRTC bus with the project's message types loaded: every
# channel, its rate and each message's fields decoded (docs/distributed.md,
# "Watching the bus with lcm-spy"). Installs what is missing (Debian packages,
# by name, only those missing), builds the types' jar (lcmtypes/java, a CMake
# project of its own: no C++ dependency needed) and starts the GUI.
#
#   scripts/spy.sh [--lcm-url URL] [--logplayer LOG] [--check] [--no-install]
#
#   --lcm-url URL    the bus to watch (default $LCM_DEFAULT_URL, else the project's
#                    udpm://239.255.76.91:7691?ttl=0; on a LAN the system's URL with ttl=1)
#   --logplayer LOG  start lcm-logplayer-gui on a session log instead: it plays LOG onto
#                    the URL (run a second spy.sh to watch it)
#   --check          only install the build's needs, build the jar and check it holds a
#                    class for every lcmtypes/*.lcm that Java loads; no GUI (no display needed)
#   --no-install     fail instead of installing a missing package
# The jar: ${GRTC_BUILD_DIR:-build}/spy/grtc_msgs.jar (the main build makes the same one,
# build/lcmtypes/java/grtc_msgs.jar, when it finds a JDK).
# Debian's /usr/bin/lcm-spy and lcm-logplayer-gui pass -Xincgc, which Java 9 and later
# refuse ("Unrecognized option"): this script runs their main classes itself.
# Exit codes: 0 done (the GUI closed), 2 bad input (flag, log file), 3 a package could not
# be installed or the jar not built or checked, 4 no display (DISPLAY unset: Java's windows need X11).
set -euo pipefail
CALLER_DIR=$PWD  # --logplayer LOG is relative to where spy.sh was called from
cd "$(dirname "$0")/.."
URL=${LCM_DEFAULT_URL:-"udpm://239.255.76.91:7691?ttl=0"}
BUILD_DIR=${GRTC_BUILD_DIR:-build}/spy
LOG=""
CHECK=0
INSTALL=1
die() {  # code, message
  echo "spy.sh: $2" >&2
  exit "$1"
}
while (($#)); do
  case $1 in
    --lcm-url | --logplayer) (($# >= 2)) || die 2 "$1 needs a value" ;;&
    --lcm-url) URL=$2; shift 2 ;;
    --logplayer) LOG=$2; [[ $LOG == /* ]] || LOG=$CALLER_DIR/$LOG; shift 2 ;;
    --check) CHECK=1; shift ;;
    --no-install) INSTALL=0; shift ;;
    -h | --help) sed -n '2,/^set -euo/p' "$0" | sed '$d; s/^# \{0,1\}//'; exit 0 ;;
    *) die 2 "unknown flag '$1' (--help lists them)" ;;
  esac
done
[[ -z $LOG || -r $LOG ]] || die 2 "--logplayer $LOG: cannot read"
[[ $URL =~ ^(udpm|tcpq|memq|file):// ]] || die 2 "--lcm-url '$URL': not an LCM URL (udpm://GROUP:PORT?ttl=N)"
((CHECK)) || [[ -n ${DISPLAY:-} ]] ||
  die 4 "no display (DISPLAY is not set): lcm-spy is a window (ssh -X, or --check to build the jar only)"

# --- what is missing, as Debian packages: a file or command each stands for.
need=()
want() {  # package, test...
  local pkg=$1
  shift
  "$@" >/dev/null 2>&1 || need+=("$pkg")
}
has_jdk() { command -v javac && command -v jar; }
# A headless JRE has no AWT for a window: the GUI needs a full one (X11 libraries).
has_gui_java() { command -v java && test -f "$(dirname "$(dirname "$(readlink -f "$(command -v java)")")")/lib/libawt_xawt.so"; }
want cmake command -v cmake
want liblcm-bin command -v lcm-gen
want liblcm-java test -f /usr/share/java/lcm.jar
want default-jdk-headless has_jdk
if ((!CHECK)); then
  want libjchart2d-java test -f /usr/share/java/jchart2d.jar  # lcm-spy's plots
  want default-jre has_gui_java
fi
mkdir -p "$BUILD_DIR"
if ((${#need[@]})); then
  ((INSTALL)) || die 3 "missing: ${need[*]} (apt-get install --no-install-recommends ${need[*]})"
  echo "spy.sh: installing ${need[*]}" >&2
  SUDO=""
  [[ $(id -u) -ne 0 ]] && SUDO="sudo"
  # Package look-ups find nothing on a fresh machine before an update: update once if one fails.
  for p in "${need[@]}"; do
    if ! apt-cache show "$p" >/dev/null 2>&1; then
      $SUDO apt-get update -qq || die 3 "apt-get update failed"
      break
    fi
  done
  if ! DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${need[@]}" \
    >"$BUILD_DIR/apt.log" 2>&1; then
    tail -n 5 "$BUILD_DIR/apt.log" >&2
    die 3 "could not install ${need[*]}"
  fi
fi

# --- the jar, rebuilt when an .lcm file changed.
if ! { cmake -S lcmtypes/java -B "$BUILD_DIR" && cmake --build "$BUILD_DIR"; } >"$BUILD_DIR/build.log" 2>&1; then
  tail -n 20 "$BUILD_DIR/build.log" >&2
  die 3 "could not build the jar (log: $BUILD_DIR/build.log)"
fi
JAR=$BUILD_DIR/grtc_msgs.jar
[[ -f $JAR ]] || die 3 "the jar was not built: $(grep -m1 'not built' "$BUILD_DIR/build.log" || echo "see $BUILD_DIR/build.log")"
LCM_JAR=/usr/share/java/lcm.jar

# Every type the C++ side sends has a class here, and lcm-spy's class discovery finds it.
found=$(java -cp "$JAR:$LCM_JAR" lcm.util.ClassDiscoverer 2>/dev/null | sed -n 's/.* class grtc_msgs\.\([a-z0-9_]*\)$/\1/p' | sort)
expected=$(cd lcmtypes && ls ./*.lcm | sed 's|^\./||; s|\.lcm$||' | sort)
[[ $found == "$expected" ]] ||
  die 3 "$JAR: classes differ from lcmtypes/*.lcm: missing $(comm -13 <(echo "$found") <(echo "$expected") | tr '\n' ' ')"
echo "spy.sh: $JAR: $(wc -l <<<"$found") types (package grtc_msgs)" >&2
((CHECK)) && exit 0

[[ $URL == udpm://* ]] && scripts/multicast_route.sh
CP="$LCM_JAR:/usr/share/java/jchart2d.jar:$JAR"
if [[ -n $LOG ]]; then
  echo "spy.sh: lcm-logplayer-gui playing $LOG onto $URL" >&2
  exec java -Djava.net.preferIPv4Stack=true -Xmx256m -cp "$CP" lcm.logging.LogPlayer --lcm-url="$URL" "$LOG"
fi
echo "spy.sh: lcm-spy on $URL" >&2
exec java -Djava.net.preferIPv4Stack=true -Xmx256m -cp "$CP" lcm.spy.Spy --lcm-url="$URL"
