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
  ompl-demos  # ompl_benchmark_statistics: tests read our OMPL benchmark logs with it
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
if ! cmake --build "$BUILD_DIR" -j"$(nproc)" >"$BUILD_DIR/build.log" 2>&1; then
  grep -E -A5 'error|Error' "$BUILD_DIR/build.log" | head -60
  echo "setup: build failed (full log: $BUILD_DIR/build.log)" >&2
  exit 1
fi
