# The runtime's stand-in pipeline, `arfluid bench pipeline` (sourced by
# cli_contract.sh): it runs, prints rates and a summary, writes a trace, and
# rejects bad values with exit 2 naming the option.
rt_tmp=$(mktemp -d)
expect pipeline_runs 0 "render +[0-9.]+/s" -- "$ARFLUID" bench pipeline --duration 1
expect pipeline_summary 0 "^summary: .*frames captured [1-9]" -- "$ARFLUID" bench pipeline --duration 1 --fps 60
expect pipeline_trace 0 "trace: $rt_tmp/t.json" -- "$ARFLUID" bench pipeline --duration 1 --trace "$rt_tmp/t.json"
expect pipeline_trace_file 0 '"traceEvents"' -- head -c 200 "$rt_tmp/t.json"
expect pipeline_trace_only_file 0 "" -- test "$(ls -A "$rt_tmp")" = t.json
expect pipeline_duration_abc 2 "--duration" -- "$ARFLUID" bench pipeline --duration abc
expect pipeline_fps_negative 2 "--fps" -- "$ARFLUID" bench pipeline --fps -3
expect pipeline_fps_zero 2 "--fps" -- "$ARFLUID" bench pipeline --fps 0
expect pipeline_trace_bad_dir 2 "no_such_dir" -- "$ARFLUID" bench pipeline --duration 1 --trace "$rt_tmp/no_such_dir/t.json"
expect pipeline_fps_missing 2 "--fps" -- "$ARFLUID" bench pipeline --fps
rm -rf "$rt_tmp"
