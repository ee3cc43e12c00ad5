#!/usr/bin/env bash
# Runs a command under a private Xvfb that picks a free display itself
# (-displayfd), so it cannot collide with another X server on the same display
# number (xvfb-run -a only looks at lock files, not at abstract sockets).
# Usage: with_xvfb.sh command args...
set -u
out=$(mktemp)
Xvfb -displayfd 3 -screen 0 1280x1024x24 -nolisten tcp 3>"$out" 2>/dev/null &
xvfb_pid=$!
trap 'kill $xvfb_pid 2>/dev/null; wait $xvfb_pid 2>/dev/null; rm -f "$out"' EXIT
for _ in $(seq 100); do
  [[ -s $out ]] && break
  kill -0 $xvfb_pid 2>/dev/null || { echo "with_xvfb.sh: Xvfb exited before it was ready" >&2; exit 1; }
  sleep 0.1
done
[[ -s $out ]] || { echo "with_xvfb.sh: Xvfb gave no display in 10 s" >&2; exit 1; }
export DISPLAY=":$(head -n1 "$out")"
"$@"
