# `arfluid run` and `arfluid demo`, the live application (sourced by
# cli_contract.sh). Small frames (640x480) keep it quick on lavapipe.
run_tmp=$(mktemp -d)
small=(--width 640 --height 480)
# The synthetic camera's calibration at 640x480 (f scales with the width).
sed -e 's/image_width: 1280/image_width: 640/; s/image_height: 720/image_height: 480/' \
    -e 's/data: \[ 900., 0., 639.5, 0., 900., 359.5, 0., 0., 1. \]/data: [ 450., 0., 319.5, 0., 450., 239.5, 0., 0., 1. ]/' \
    "$(dirname "$0")/../calib/synthetic_1280x720.yaml" >"$run_tmp/cam640.yaml"

# Offline (lock-step): every frame rendered, named by its input frame id, with frames.csv and an MP4.
expect run_headless 0 "summary: .*rendered 45; dropped: camera 0, capture->pose 0, pose->render 0, unaccounted 0" -- \
  "$ARFLUID" run --headless --out "$run_tmp/a" --duration 1.5 "${small[@]}"
expect run_pngs 0 "^45$" -- bash -c "ls '$run_tmp/a' | grep -c '^frame_0000[0-4][0-9].png$'"
expect run_png_last 0 "" -- test -s "$run_tmp/a/frame_000044.png"
expect run_frames_csv 0 "^46$" -- bash -c "wc -l <'$run_tmp/a/frames.csv'"
expect run_frames_csv_header 0 "^frame,t,latency_ms,world_found" -- head -1 "$run_tmp/a/frames.csv"
expect run_mp4 0 "" -- test -s "$run_tmp/a/run.mp4"
expect run_no_overlay 0 "" -- test "$(ls "$run_tmp/a" | grep -vc '^frame_')" -eq 2

# A recorded file run twice headless gives identical frames.
for out in b c; do
  expect "run_file_$out" 0 "rendered 45" -- "$ARFLUID" run --input "$run_tmp/a/frame_%06d.png" --fps 30 \
    --calib "$run_tmp/cam640.yaml" --headless --out "$run_tmp/$out"
done
expect run_file_identical 0 "^45$" -- bash -c \
  "cd '$run_tmp/b' && n=0; for f in frame_*.png; do cmp -s \$f ../c/\$f || exit 1; n=\$((n+1)); done; echo \$n"

# Real time, with a trace.
expect run_realtime 0 "summary: .*\(real time\)" -- "$ARFLUID" run --headless --out "$run_tmp/rt" --realtime --duration 1 \
  --trace "$run_tmp/t.json" "${small[@]}"
expect run_trace_file 0 '"traceEvents"' -- head -c 200 "$run_tmp/t.json"

# Ctrl-C mid-run: a clean stop, the summary, and only complete files.
"$ARFLUID" run --headless --out "$run_tmp/int" --frames 3000 "${small[@]}" >"$run_tmp/int.log" 2>&1 &
pid=$!; wait_for_handlers $pid; sleep 2; kill -INT $pid; wait $pid; echo $? >"$run_tmp/int.rc"
expect run_sigint_exit 0 "^0$" -- cat "$run_tmp/int.rc"
expect run_sigint_summary 0 "stopped by SIGINT" -- cat "$run_tmp/int.log"
expect run_sigint_complete 0 "" -- bash -c \
  "cd '$run_tmp/int' && ! ls -A | grep -q tmp && test \$(ls frame_*.png | wc -l) -eq \$((\$(wc -l <frames.csv) - 1)) && test \$(ls frame_*.png | wc -l) -gt 0"

# --reconnect: a source that ends (or fails) is opened again and the frame ids go on.
"$ARFLUID" run --headless --out "$run_tmp/rec" --frames 10 --reconnect 0.1 "${small[@]}" >"$run_tmp/rec.log" 2>&1 &
pid=$!; wait_for_handlers $pid; wait_for_file "$run_tmp/rec/frame_000016.png" 60; kill -INT $pid; wait $pid
expect run_reconnect_reopened 0 "source reopened [1-9][0-9]* times \(last lost: synthetic camera: end of script after 10 frames\)" -- cat "$run_tmp/rec.log"
expect run_reconnect_ids_go_on 0 "" -- test -s "$run_tmp/rec/frame_000015.png"
expect run_reconnect_bad 2 "--reconnect" -- "$ARFLUID" run --reconnect -1 --headless --out "$run_tmp/x"

# `arfluid demo` without a display: headless into --out.
expect demo_headless 0 "frames: 30 PNGs in $run_tmp/demo" -- env -u DISPLAY -u WAYLAND_DISPLAY \
  "$ARFLUID" demo --duration 1 --out "$run_tmp/demo" "${small[@]}"

# Bad input: one line naming the option or file, exit 2, nothing started.
expect run_headless_needs_out 2 "--headless" -- "$ARFLUID" run --headless
expect run_no_display 2 "--headless --out" -- env -u DISPLAY -u WAYLAND_DISPLAY "$ARFLUID" run "${small[@]}"
expect run_calib_size 2 "cam640.yaml" -- "$ARFLUID" run --calib "$run_tmp/cam640.yaml" --headless --out "$run_tmp/x"
expect run_missing_scene 2 "no_such.yaml" -- "$ARFLUID" run --scene "$run_tmp/no_such.yaml" --headless --out "$run_tmp/x"
expect run_missing_input 2 "no_such.mp4" -- "$ARFLUID" run --input "$run_tmp/no_such.mp4" --calib "$run_tmp/cam640.yaml" \
  --headless --out "$run_tmp/x"
expect run_backend_cuda 2 "--backend" -- "$ARFLUID" run --backend cuda --headless --out "$run_tmp/x"
expect run_duration_nan 2 "--duration" -- "$ARFLUID" run --duration nan --headless --out "$run_tmp/x"
expect run_fps_negative 2 "--fps" -- "$ARFLUID" run --fps -1 --headless --out "$run_tmp/x"
expect run_trace_bad_dir 2 "no_such_dir" -- "$ARFLUID" run --trace "$run_tmp/no_such_dir/t.json" --headless --out "$run_tmp/x"
expect run_nothing_written 0 "" -- test ! -e "$run_tmp/x"
rm -rf "$run_tmp"

# `arfluid stress`: the real pipeline under injected faults; the last line is the verdict.
stress_tmp=$(mktemp -d)
expect stress_short 0 "" -- bash -c "'$ARFLUID' stress --duration 8 --seed 3 >'$stress_tmp/log' 2>&1"
expect stress_verdict_last 0 "^stress: PASS: every invariant held over [3-9] cycles" -- tail -1 "$stress_tmp/log"
expect stress_accounts 0 "unaccounted 0; frame order broken 0 times; queue bound exceeded 0 times" -- cat "$stress_tmp/log"
expect stress_faults_injected 0 "injected [1-9][0-9]* stage stalls, [0-9]+ source stops, [1-9][0-9]* slow renders" -- cat "$stress_tmp/log"
expect stress_duration_bad 2 "--duration" -- "$ARFLUID" stress --duration -1
# The watchdog: a stage made to hang is named, with every stage's counters, and the run fails.
expect stress_watchdog_pose 1 "watchdog: stage 'pose' made no progress for 3 s.*\| pose in" -- \
  timeout 60 "$ARFLUID" stress --duration 20 --hang-stage pose
expect stress_watchdog_sim 1 "stress: FAIL: stage 'sim' stuck" -- timeout 60 "$ARFLUID" stress --duration 20 --hang-stage sim
rm -rf "$stress_tmp"
