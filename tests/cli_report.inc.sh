# profiling/report.py, the live latency report (sourced by cli_contract.sh): a
# short real-time run with --profile and --trace, then the report from it.
report_tmp=$(mktemp -d)
report_py="$(dirname "$0")/../profiling/report.py"

expect report_run 0 "^profile: $report_tmp/profile.json" -- "$ARFLUID" run --headless --out "$report_tmp/run" --realtime \
  --duration 1.5 --width 640 --height 480 --profile "$report_tmp/profile.json" --trace "$report_tmp/trace.json"
expect report_write 0 "wrote .*latency_histogram.png, .*timeline.png, .*report.md" -- python3 "$report_py" \
  --profile "$report_tmp/profile.json" --trace "$report_tmp/trace.json" --frames "$report_tmp/run/frames.csv" \
  --out "$report_tmp/r"
for png in latency_histogram timeline; do  # a PNG, by its signature
  expect "report_${png}_png" 0 "PNG" -- head -c 4 "$report_tmp/r/$png.png"
done
expect report_md_stages 0 "^6$" -- bash -c "grep -cE '^\| (capture|pose|render|sim step|mesh|end to end \(capture->render\)) \| [0-9]+ \| [0-9.]+ \|' '$report_tmp/r/report.md'"
expect report_md_sections 0 "^5$" -- bash -c "grep -cE '^## (Drops by queue|Simulation|Against the synthetic truth|Throughput|Threads in the trace)' '$report_tmp/r/report.md'"
expect report_md_links 0 "^2$" -- bash -c "grep -cE '\]\((latency_histogram|timeline)\.png\)' '$report_tmp/r/report.md'"
# Without frames.csv the histogram comes from the trace.
expect report_trace_only 0 "wrote .*latency_histogram.png" -- python3 "$report_py" --profile "$report_tmp/profile.json" \
  --trace "$report_tmp/trace.json" --out "$report_tmp/t"
# Bad input: one line naming the file, exit 2.
head -c 100 "$report_tmp/profile.json" >"$report_tmp/cut.json"
expect report_bad_profile 2 "cut.json: not JSON" -- python3 "$report_py" --profile "$report_tmp/cut.json" --out "$report_tmp/x"
expect report_missing_trace 2 "no_such.json" -- python3 "$report_py" --profile "$report_tmp/profile.json" \
  --trace "$report_tmp/no_such.json" --out "$report_tmp/x"
expect report_not_a_trace 2 "profile.json: not a Chrome trace" -- python3 "$report_py" --profile "$report_tmp/profile.json" \
  --trace "$report_tmp/profile.json" --out "$report_tmp/x"
expect report_nothing_written 0 "" -- test ! -e "$report_tmp/x"
rm -rf "$report_tmp"
