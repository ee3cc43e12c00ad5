# expect NAME EXPECTED_RC GREP_PATTERN -- command...: runs the command, checks
# its exit status and (when PATTERN is not empty) that its output matches;
# counts into $passes and $fails. Sourced by the CLI test scripts.
fails=0
passes=0

expect() {
  local name=$1 want=$2 pattern=$3
  shift 4
  local out rc
  out=$("$@" 2>&1)
  rc=$?
  if [[ $rc -ne $want ]]; then
    echo "FAIL $name: exit $rc, wanted $want; output: $out"
    fails=$((fails + 1))
  elif [[ -n $pattern ]] && ! grep -qE -- "$pattern" <<<"$out"; then
    echo "FAIL $name: output lacks /$pattern/: $out"
    fails=$((fails + 1))
  else
    echo "ok   $name"
    passes=$((passes + 1))
  fi
}

# A background job of a script starts with SIGINT ignored, so a signal sent before arfluid's
# main() installs its handlers is lost: a test that stops a run waits for them first.
wait_for_handlers() {  # wait_for_handlers PID: until it catches SIGINT (SigCgt in /proc), at most 10 s
  local i mask
  for i in $(seq 200); do
    mask=$(awk '/^SigCgt:/ {print $2}' "/proc/$1/status" 2>/dev/null)
    [[ -n $mask ]] && (((16#$mask & 2) != 0)) && return
    sleep 0.05
  done
}

wait_for_file() {  # wait_for_file PATH SECONDS: until PATH exists, at most SECONDS (a loaded machine renders slower)
  local i
  for i in $(seq $(($2 * 20))); do
    [[ -e $1 ]] && return
    sleep 0.05
  done
}
