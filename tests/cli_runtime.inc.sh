# Runtime demo checks (sourced by cli_contract.sh): it runs, prints rates and a
# summary, writes a trace, and rejects bad values with exit 2 naming the option.
rt_tmp=$(mktemp -d)
expect demo_runs 0 "render +[0-9.]+/s" -- "$ARFLUID" demo --duration 1
expect demo_summary 0 "^summary: .*frames captured [1-9]" -- "$ARFLUID" demo --duration 1 --fps 60
expect demo_trace 0 "trace: $rt_tmp/t.json" -- "$ARFLUID" demo --duration 1 --trace "$rt_tmp/t.json"
expect demo_trace_file 0 '"traceEvents"' -- head -c 200 "$rt_tmp/t.json"
expect demo_trace_only_file 0 "" -- test "$(ls -A "$rt_tmp")" = t.json
expect demo_duration_abc 2 "--duration" -- "$ARFLUID" demo --duration abc
expect demo_fps_negative 2 "--fps" -- "$ARFLUID" demo --fps -3
expect demo_fps_zero 2 "--fps" -- "$ARFLUID" demo --fps 0
expect demo_trace_bad_dir 2 "no_such_dir" -- "$ARFLUID" demo --duration 1 --trace "$rt_tmp/no_such_dir/t.json"
expect demo_fps_missing 2 "--fps" -- "$ARFLUID" demo --fps
rm -rf "$rt_tmp"
