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
