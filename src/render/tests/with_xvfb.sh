#!/usr/bin/env bash
# Runs a command under a private Xvfb on a random high display number.
# Other X servers sharing this machine's network namespace (abstract sockets
# are not seen by xvfb-run -a's lock-file check) took :0 and :99 in earlier
# runs and answered our client instead; a random display in 200..999 that our
# own Xvfb starts on (it reports readiness through -displayfd) avoids them.
# Usage: with_xvfb.sh command args...
set -u
out=$(mktemp)
xvfb_pid=""
trap '[[ -n $xvfb_pid ]] && kill $xvfb_pid 2>/dev/null; rm -f "$out"' EXIT
for _ in 1 2 3 4 5; do
  display=$((200 + RANDOM % 800))
  : >"$out"
  Xvfb ":$display" -displayfd 3 -screen 0 1280x1024x24 -nolisten tcp 3>"$out" 2>/dev/null &
  xvfb_pid=$!
  for _ in $(seq 100); do
    [[ -s $out ]] && break
    kill -0 $xvfb_pid 2>/dev/null || break
    sleep 0.1
  done
  [[ -s $out ]] && break
  kill $xvfb_pid 2>/dev/null
  xvfb_pid=""
done
[[ -n $xvfb_pid ]] || { echo "with_xvfb.sh: could not start Xvfb" >&2; exit 1; }
export DISPLAY=":$display"
"$@"
