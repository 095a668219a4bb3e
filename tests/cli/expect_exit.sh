#!/bin/sh
# Runs a command and checks its exact exit code (ctest's WILL_FAIL only knows
# "non-zero"). With --stderr REGEX, the first line of stderr must match it too,
# process log lines ("[12:34:56.789] role: level: ...", e.g. "no lab key")
# left out.
#   expect_exit.sh [--stderr REGEX] CODE command [args...]
stderr_regex=""
if [ "$1" = "--stderr" ]; then
  stderr_regex="$2"
  shift 2
fi
if [ $# -lt 2 ]; then
  echo "usage: expect_exit.sh [--stderr REGEX] CODE command [args...]" >&2
  exit 2
fi
expected="$1"
shift
err_file="$(mktemp)"
trap 'rm -f "$err_file"' EXIT
"$@" 2>"$err_file"
actual=$?
cat "$err_file" >&2
if [ "$actual" -ne "$expected" ]; then
  echo "expect_exit.sh: expected exit code $expected, got $actual from: $*" >&2
  exit 1
fi
if [ -n "$stderr_regex" ] &&
  ! grep -Ev '^\[[0-9]{2}:[0-9]{2}:[0-9]{2}\.[0-9]{3}\] ' "$err_file" | head -n 1 | grep -Eq -- "$stderr_regex"; then
  echo "expect_exit.sh: first stderr line (log lines left out) does not match /$stderr_regex/" >&2
  exit 1
fi
exit 0
