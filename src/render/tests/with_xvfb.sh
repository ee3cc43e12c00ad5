#!/usr/bin/env bash
# Runs a command under a private Xvfb and passes on its exit status.
# -noreset: the window test opens a GLFW window, closes it (the last client
# goes, so a default X server resets) and opens another; a client that
# connects while the server resets is refused ("Failed to open display").
# That race failed CI and 5 of 6 runs here with the cores loaded; with
# -noreset 8 of 8 passed. The display number is random in 200..999 so that
# parallel runs do not collide, and Xvfb reports readiness through -displayfd.
# Xvfb's own messages are printed when the command fails.
# Usage: with_xvfb.sh command args...
set -u
ready=$(mktemp)
log=$(mktemp)
xvfb_pid=""
trap '[[ -n $xvfb_pid ]] && kill $xvfb_pid 2>/dev/null; rm -f "$ready" "$log"' EXIT
for _ in 1 2 3 4 5; do
  display=$((200 + RANDOM % 800))
  : >"$ready"
  Xvfb ":$display" -displayfd 3 -screen 0 1280x1024x24 -nolisten tcp -noreset 3>"$ready" 2>"$log" &
  xvfb_pid=$!
  for _ in $(seq 100); do
    [[ -s $ready ]] && break
    kill -0 $xvfb_pid 2>/dev/null || break
    sleep 0.1
  done
  [[ -s $ready ]] && break
  kill $xvfb_pid 2>/dev/null
  xvfb_pid=""
done
if [[ -z $xvfb_pid ]]; then
  echo "with_xvfb.sh: could not start Xvfb; its last messages:" >&2
  cat "$log" >&2
  exit 1
fi
export DISPLAY=":$(tr -dc 0-9 <"$ready")"
"$@"
status=$?
if [[ $status -ne 0 ]]; then
  echo "with_xvfb.sh: '$*' exited $status on DISPLAY=$DISPLAY; Xvfb's messages:" >&2
  cat "$log" >&2
fi
exit $status
