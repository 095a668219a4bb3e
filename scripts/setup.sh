#!/usr/bin/env bash
# Installs the Debian packages GRTC needs (only those missing), then configures
# and builds in build/ (Release, all cores). Idempotent; quiet when all is present.
set -euo pipefail
cd "$(dirname "$0")/.."

PACKAGES=(
  build-essential cmake pkg-config
  libmujoco-dev libompl-dev liblcm-dev liblcm-bin libeigen3-dev
  libgtest-dev libcli11-dev nlohmann-json3-dev libfmt-dev libspdlog-dev
  libcairo2-dev iproute2 libncurses-dev tmux
  libsodium-dev  # the lab key: message authentication (crypto_auth)
  nftables  # scripts/lab.sh and scripts/lossy_netns.sh: random loss of UDP packets and IP fragments (no netem here)
  ompl-demos  # ompl_benchmark_statistics: tests read our OMPL benchmark logs with it
  ffmpeg  # session videos (--video): encoding, and ffprobe in the tests
  # The 3D view (grtc_render3d, grtc-viewer): headers of EGL, OSMesa and GLFW; Mesa's
  # software EGL (surfaceless platform) and its driver; Xvfb for the viewer's test.
  libegl-dev libegl-mesa0 libgl1-mesa-dri libosmesa6-dev libglfw3-dev xvfb
  # grtc_msgs.jar, the types for lcm-spy (lcmtypes/java; scripts/spy.sh) and its test:
  # lcm.jar and a JDK without GUI libraries (about 80 MB to download, 270 MB installed).
  liblcm-java default-jdk-headless
)

missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  echo "setup: installing ${missing[*]}"
  SUDO=""
  [[ $(id -u) -ne 0 ]] && SUDO="sudo"
  # Package look-ups find nothing on a fresh machine before an update.
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi

BUILD_DIR=${GRTC_BUILD_DIR:-build}
if [[ ! -f "$BUILD_DIR/CMakeCache.txt" ]]; then
  cmake -S . -B "$BUILD_DIR" -DCMAKE_BUILD_TYPE=Release >/dev/null
fi
# Progress: the build's percentage and the time so far, as one updating line
# on a terminal, else a plain line at every tenth (a CI log stays short).
show_progress() {
  local start=$SECONDS last_tenth=-1 pct objects=0 line elapsed
  while IFS= read -r line; do
    printf '%s\n' "$line" >>"$BUILD_DIR/build.log"
    [[ $line =~ ^\[\ *([0-9]+)%\] ]] || continue
    pct=${BASH_REMATCH[1]}
    [[ $line == *"Building CXX object"* ]] && objects=$((objects + 1))
    elapsed=$(printf '%d:%02d' $(((SECONDS - start) / 60)) $(((SECONDS - start) % 60)))
    if [[ -t 1 ]]; then
      printf '\rsetup: building %3d %% (%d files compiled), %s elapsed ' "$pct" "$objects" "$elapsed"
    elif ((pct / 10 > last_tenth)); then
      last_tenth=$((pct / 10))
      echo "setup: building $pct % ($objects files compiled), $elapsed elapsed"
    fi
  done
  [[ -t 1 ]] && echo
  return 0
}
: >"$BUILD_DIR/build.log"
set +o pipefail
cmake --build "$BUILD_DIR" -j"$(nproc)" 2>&1 | show_progress
status=${PIPESTATUS[0]}
set -o pipefail
if ((status != 0)); then
  grep -E -A5 'error|Error' "$BUILD_DIR/build.log" | head -60
  echo "setup: build failed (full log: $BUILD_DIR/build.log)" >&2
  exit 1
fi
