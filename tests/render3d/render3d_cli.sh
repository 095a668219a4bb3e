#!/usr/bin/env bash
# grtc-scene render --view 3d headless: both GL back-ends draw a picture that is
# not blank; when no GL context can be made (EGL forced, Mesa's drivers
# hidden) the tool says so in one line and exits 2; bad GRTC_GL, --plan or a
# non-PNG output are refused with exit 2.
#   render3d_cli.sh BUILD_DIR SOURCE_DIR
set -uo pipefail
BUILD=$1 SRC=$2
SCENE_CLI=$BUILD/simulator/grtc-scene
PROBE=$BUILD/tests/png_probe
WORK=$(mktemp -d "${TMPDIR:-/tmp}/grtc-render3d-XXXXXX")
trap 'rm -rf "$WORK"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
SCENE=$SRC/scenes/bench/scene_02.xml

for gl in egl osmesa; do
  GRTC_GL=$gl "$SCENE_CLI" render "$SCENE" --view 3d --out "$WORK/$gl.png" >/dev/null 2>"$WORK/$gl.err" ||
    fail "GRTC_GL=$gl: exit $?: $(cat "$WORK/$gl.err")"
  read -r w h var < <("$PROBE" stats "$WORK/$gl.png") || fail "GRTC_GL=$gl: unreadable picture"
  [[ $w == 960 && $h == 720 ]] || fail "GRTC_GL=$gl: picture is ${w}x$h, expected 960x720"
  awk -v v="$var" 'BEGIN { exit !(v > 500) }' || fail "GRTC_GL=$gl: picture looks blank (variance $var)"
done
# The two back-ends are the same Mesa rasteriser: nearly the same picture.
share=$("$PROBE" differ "$WORK/egl.png" "$WORK/osmesa.png")
awk -v s="$share" 'BEGIN { exit !(s < 0.02) }' || fail "EGL and OSMesa pictures differ in $share of the pixels"

expect() {  # code, stderr regex, command...
  local code=$1 regex=$2
  shift 2
  "$@" >/dev/null 2>"$WORK/err"
  local got=$?
  [[ $got -eq $code ]] || fail "exit $got (expected $code) from: $* ($(cat "$WORK/err"))"
  [[ $(wc -l <"$WORK/err") -eq 1 ]] || fail "expected one line on stderr from: $*, got: $(cat "$WORK/err")"
  grep -Eq -- "$regex" "$WORK/err" || fail "stderr of $* does not match /$regex/: $(cat "$WORK/err")"
}
# No GL context: EGL forced, the software driver (swrast_dri.so) not found.
expect 2 '^grtc-scene: no GL context for the 3D view \(GRTC_GL=egl\): EGL: no surfaceless EGL display .*libgl1-mesa-dri' \
  env GRTC_GL=egl LIBGL_DRIVERS_PATH=/nonexistent "$SCENE_CLI" render "$SCENE" --view 3d --out "$WORK/x.png"
[[ -e $WORK/x.png ]] && fail "a picture was written without a GL context"
# auto falls back to OSMesa, which carries its own rasteriser.
GRTC_GL=auto LIBGL_DRIVERS_PATH=/nonexistent "$SCENE_CLI" render "$SCENE" --view 3d --out "$WORK/auto.png" >/dev/null 2>&1 ||
  fail "GRTC_GL=auto did not fall back to OSMesa"
expect 2 "^grtc-scene: GRTC_GL 'vulkan': expected auto, egl or osmesa" \
  env GRTC_GL=vulkan "$SCENE_CLI" render "$SCENE" --view 3d --out "$WORK/x.png"
expect 2 '^grtc-scene: render: --plan is drawn on the top-down views' \
  "$SCENE_CLI" render "$SCENE" --view 3d --plan "$SRC/tests/cli/plan_without_states.json" --out "$WORK/x.png"
expect 2 '^grtc-scene: .*x\.svg: a 3d picture is a \.png' "$SCENE_CLI" render "$SCENE" --view 3d --out "$WORK/x.svg"
echo "render3d_cli: ok"
