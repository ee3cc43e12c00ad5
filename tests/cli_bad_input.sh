#!/usr/bin/env bash
# Bad input for every command, by class: output targets that are not regular
# files, a full disk, SIGINT/SIGTERM mid-run, a non-empty --out, strict numbers
# in every numeric option, and nonsense in every file format. Each bad input
# must give one line naming the option or file and the fault, exit 2 (128 +
# the signal for a stopped batch command), and leave what was there before
# untouched: no temporary file, no half file, a device still a device.
# Usage: cli_bad_input.sh path/to/arfluid (a test of its own beside cli_contract).
set -u
ARFLUID=$1
source "$(dirname "$0")/expect.sh"
B=$(mktemp -d)
ARFLUID=$(cd "$(dirname "$ARFLUID")" && pwd)/$(basename "$ARFLUID")  # the subshells below change folder
ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)

# Inputs: a small particle set, its scene, a scene that runs long enough to be interrupted.
{
  echo "id,x,y,z,vx,vy,vz"
  n=0
  for i in 0 1 2 3; do for j in 0 1 2 3; do for k in 0 1 2 3; do echo "$n,0.0$i,0.0$j,0.0$k,0,0,0"; n=$((n + 1)); done; done; done
} >"$B/p.csv"
scene_head='%YAML:1.0
---
particle_spacing: 0.02
container: { min: [0, 0, 0], max: [0.2, 0.1, 0.2] }
blocks:
  - { min: [0, 0, 0], max: [0.08, 0.1, 0.12] }'
bad_scene() {  # bad_scene NAME EXTRA_LINES: the good scene with more keys
  printf '%s\n%s\n' "$scene_head" "$2" >"$B/$1.yaml"
}
bad_scene good ""
sed -e 's/image_width: 1280/image_width: 320/; s/image_height: 720/image_height: 240/' \
  -e 's/data: \[ 900., 0., 639.5, 0., 900., 359.5,/data: [ 225., 0., 159.5, 0., 225., 119.5,/' "$ROOT/calib/synthetic_1280x720.yaml" >"$B/cal320.yaml"

# What a refused write must leave: nothing new in $B/t but what the test made.
mkdir "$B/t"
mkfifo "$B/t/fifo"
mkdir "$B/t/dir"
echo "precious" >"$B/t/real"
ln -s real "$B/t/link"
targets=("$B/t/fifo" "$B/t/dir" "$B/t/link" /dev/full)
kinds=(fifo dir link devfull)
faults=("is a FIFO, not a regular file" "is a directory" "is a symbolic link .*does not write through links" \
        "is a character device, not a regular file")
refuse_targets() {  # refuse_targets NAME WHAT_PATTERN COMMAND_WITH_@OUT@...: every kind of target refused
  local name=$1 what=$2
  shift 2
  for i in "${!targets[@]}"; do
    local args=("${@//@OUT@/${targets[$i]}}")
    expect "${name}_${kinds[$i]}" 2 "^arfluid: ${targets[$i]}: cannot write $what: ${faults[$i]}" -- "${args[@]}"
  done
}
refuse_targets mesh_out "the mesh" "$ARFLUID" mesh --particles "$B/p.csv" --out @OUT@
refuse_targets track_out "the poses CSV" "$ARFLUID" track --frames 1 --out @OUT@
refuse_targets markers_out "the sheet" "$ARFLUID" markers --out @OUT@
refuse_targets calibrate_out "the calibration file" "$ARFLUID" calibrate --input synthetic:charuco --out @OUT@
refuse_targets render_out "the image" "$ARFLUID" render --mesh x.ply --calib x.yaml --cam-pose 0,0,0,1,0,0,0 --background synthetic --out @OUT@
refuse_targets run_trace "the trace \(--trace\)" "$ARFLUID" run --headless --out "$B/never" --trace @OUT@
refuse_targets run_profile "the profile \(--profile\)" "$ARFLUID" run --headless --out "$B/never" --profile @OUT@
refuse_targets bench_pipeline_trace "the trace \(--trace\)" "$ARFLUID" bench pipeline --duration 1 --trace @OUT@
# The markers' tool sheet beside F.png: refused before the board sheet is written.
ln -s real "$B/t/sheet_tool.png"
expect markers_tool_sheet_link 2 "sheet_tool.png: cannot write the tool sheet: is a symbolic link" -- \
  "$ARFLUID" markers --out "$B/t/sheet.png"
expect markers_tool_sheet_nothing_written 0 "" -- test ! -e "$B/t/sheet.png"
# A dump name taken by a FIFO in the --out folder of sim (--overwrite clears only regular files).
mkdir "$B/simfifo" && mkfifo "$B/simfifo/particles_000000.csv"
expect sim_dump_fifo 2 "particles_000000.csv: cannot write the particle dump: is a FIFO" -- \
  "$ARFLUID" sim --scene "$B/good.yaml" --steps 1 --out "$B/simfifo" --overwrite
expect render_out_no_encoder 2 "x.xyz: cannot write an image of type '.xyz' \(use .png\)" -- \
  "$ARFLUID" render --mesh x.ply --calib x.yaml --cam-pose 0,0,0,1,0,0,0 --background synthetic --out "$B/x.xyz"
expect calibrate_out_extension 2 "cal.txt: --out must end in .yaml, .yml or .json" -- \
  "$ARFLUID" calibrate --input synthetic:charuco --out "$B/cal.txt"
expect targets_untouched 0 "" -- bash -c "test -p '$B/t/fifo' && test -d '$B/t/dir' && test -L '$B/t/link' &&
  test \"\$(cat '$B/t/real')\" = precious && test -c /dev/full && test -z \"\$(ls -A '$B/t/dir')\" &&
  test \"\$(ls -A '$B/t' | tr '\n' ' ')\" = 'dir fifo link real sheet_tool.png '"

# A full disk: a 64 KiB tmpfs in a private mount namespace (root only, gone when
# the namespace ends); and a file-size limit (EFBIG, the same failed write) on any machine.
full_disk() {  # full_disk SETUP_CMDS COMMAND...: runs COMMAND in $B/full, a small full filesystem
  unshare -m bash -c "mount -t tmpfs -o size=64k tmpfs '$B/full' && cd '$B/full' && $1 && exec \"\$@\"" _ "${@:2}"
}
mkdir "$B/full"
if unshare -m bash -c "mount -t tmpfs -o size=64k tmpfs '$B/full'" 2>/dev/null; then
  expect full_disk_mesh 2 "m.ply: cannot write the mesh: No space left on device" -- \
    full_disk "head -c 28000 /dev/zero >old.ply && cp old.ply m.ply" bash -c \
    "'$ARFLUID' mesh --particles '$B/p.csv' --out m.ply; rc=\$?; cmp -s m.ply old.ply && test \$(ls -A | wc -l) -eq 2 && exit \$rc"
  expect full_disk_track 2 "poses.csv: cannot write the poses CSV: No space left on device; the file keeps the [0-9]+ whole lines" -- \
    full_disk "head -c 50000 /dev/zero >filler" bash -c \
    "'$ARFLUID' track --frames 600 --width 320 --height 240 --out poses.csv; rc=\$?;
     test \"\$(awk -F, '{print NF}' poses.csv | sort -u)\" = 25 && test \"\$(tail -c 1 poses.csv | od -An -c | tr -d ' ')\" = '\n' &&
     test \$(ls -A | wc -l) -eq 2 && exit \$rc"
  expect full_disk_sim 2 "particles_[0-9]+.csv: cannot write the particle dump: No space left on device" -- \
    full_disk "true" bash -c \
    "'$ARFLUID' sim --scene '$B/good.yaml' --steps 50 --out d; rc=\$?;
     for f in d/particles_*.csv; do test \$(wc -l <\$f) -eq 121 || exit 9; done; test -z \"\$(ls -A d | grep -v '^particles_')\" && exit \$rc"
  expect full_disk_markers 2 "sheet.png: cannot write the sheet: No space left on device" -- \
    full_disk "true" bash -c "'$ARFLUID' markers --out sheet.png --dpi 600; rc=\$?; test -z \"\$(ls -A)\" && exit \$rc"
  # run --headless fills a 400 KiB disk: one line, exit 2, only whole files; a run.mp4 left holds every PNG's frame.
  expect full_disk_run 2 "^arfluid: r/frame_[0-9]+.png: cannot write the image: No space left on device$" -- \
    full_disk "true" bash -c "mount -o remount,size=400k '$B/full' && '$ARFLUID' run --headless --out r --frames 30 --width 320 --height 240 >/dev/null; rc=\$?;
     ! ls -A r | grep -q '\.tmp' && test \$(wc -l <r/frames.csv) -eq \$((\$(ls r | grep -c '^frame_') + 1)) &&
     { test ! -e r/run.mp4 || '$ARFLUID' track --input r/run.mp4 --calib '$B/cal320.yaml' --out '$B/full_back.csv' |
       grep -q \"^arfluid track: \$(ls r | grep -c '^frame_') frames\"; } && exit \$rc"
else
  echo "skip full_disk_*: cannot mount a tmpfs here (not root, or no mount namespaces); the file-size limit tests below stand in"
fi
cp "$B/good.yaml" "$B/old.ply"
expect file_size_limit_mesh 2 "m.ply: cannot write the mesh: File too large" -- bash -c \
  "cd '$B' && cp old.ply m.ply && (trap '' XFSZ; ulimit -f 4; exec '$ARFLUID' mesh --particles p.csv --out m.ply); rc=\$?;
   cmp -s m.ply old.ply && ! ls -A | grep -q '\.tmp$' && exit \$rc"
expect file_size_limit_track 2 "cannot write the poses CSV: File too large; the file keeps the [0-9]+ whole lines" -- bash -c \
  "cd '$B' && (trap '' XFSZ; ulimit -f 1; exec '$ARFLUID' track --frames 60 --width 320 --height 240 --out lim.csv); rc=\$?;
   test \"\$(awk -F, '{print NF}' lim.csv | sort -u)\" = 25 && ! ls -A | grep -q '\.tmp$' && exit \$rc"
# run.mp4 cut short by a file-size limit (OpenCV's writer reports no failed write): read back,
# found short, not kept, exit 2; the PNGs (under the limit) and frames.csv are complete.
expect file_size_limit_run_video 2 "^arfluid: vlim/run.mp4: cannot write the video: File too large \(the file-size limit, ulimit -f\); [0-9]+ of the 60 frames could be read back, so it is not kept; the 60 PNGs and frames.csv in vlim are complete$" -- bash -c \
  "cd '$B' && (trap '' XFSZ; ulimit -f 110; exec '$ARFLUID' run --headless --out vlim --frames 60 --width 320 --height 240 >/dev/null); rc=\$?;
   test \"\$(ls -A vlim | grep -v '^frame_0000[0-5][0-9].png$')\" = frames.csv && test \$(wc -l <vlim/frames.csv) -eq 61 && exit \$rc"

# SIGINT / SIGTERM mid-run: a clean stop that says how far it got, only complete files.
stop_mid_run() {  # stop_mid_run SIGNAL SECONDS LOG COMMAND...: prints the exit status
  "${@:4}" >"$3" 2>&1 &
  local pid=$!
  wait_for_handlers $pid
  sleep "$2"
  kill "-$1" $pid
  wait $pid
  echo "exit $?" >>"$3"
}
stop_mid_run INT 1.5 "$B/sim_int.log" "$ARFLUID" sim --scene "$B/good.yaml" --steps 1000000 --out "$B/sim_int"
expect sim_sigint 0 "stopped by SIGINT after step [1-9][0-9]* of 1000000; the [1-9][0-9]* dumps in .* are complete" -- cat "$B/sim_int.log"
expect sim_sigint_exit 0 "^exit 130$" -- tail -1 "$B/sim_int.log"
expect sim_sigint_no_progress_off_terminal 1 "" -- grep -q "steps/s" "$B/sim_int.log"
expect sim_sigint_files_complete 0 "" -- bash -c "cd '$B/sim_int' && test -z \"\$(ls -A | grep -v '^particles_[0-9]*\.csv$')\" &&
  for f in particles_*.csv; do test \$(wc -l <\$f) -eq 121 || exit 1; done"
stop_mid_run TERM 1.5 "$B/sim_term.log" "$ARFLUID" sim --scene "$B/good.yaml" --steps 1000000 --dump-every 7 --out "$B/sim_term"
expect sim_sigterm 0 "stopped by SIGTERM after step" -- cat "$B/sim_term.log"
expect sim_sigterm_exit 0 "^exit 143$" -- tail -1 "$B/sim_term.log"
expect sim_sigterm_no_temp 0 "" -- bash -c "! ls -A '$B/sim_term' | grep -qv '^particles_[0-9]*\.csv$'"
stop_mid_run INT 2 "$B/track_int.log" "$ARFLUID" track --frames 100000 --width 640 --height 480 --out "$B/track_int.csv"
expect track_sigint 0 "arfluid track: [1-9][0-9]* frames .*stopped by SIGINT.*wrote" -- cat "$B/track_int.log"
expect track_sigint_exit 0 "^exit 0$" -- tail -1 "$B/track_int.log"
expect track_sigint_rows_whole 0 "" -- bash -c "n=\$(grep -o '[0-9]* frames' '$B/track_int.log' | head -1 | cut -d' ' -f1);
  test \$(wc -l <'$B/track_int.csv') -eq \$((n + 1)) && test \"\$(awk -F, '{print NF}' '$B/track_int.csv' | sort -u)\" = 25 &&
  ! ls -A '$B' | grep -q '\.tmp$'"
# A command that cannot stop between units (markers drawing a 2200 dpi sheet: seconds) ends
# at once, removes what it was writing and says so.
mkdir "$B/mint"
stop_mid_run INT 0.5 "$B/markers_int.log" "$ARFLUID" markers --dpi 2200 --out "$B/mint/sheet.png"
expect markers_sigint 0 "^arfluid: ended by SIGINT; the files it was writing are removed, those it had finished are whole$" -- cat "$B/markers_int.log"
expect markers_sigint_exit_nothing_left 0 "^exit 130$" -- bash -c "test -z \"\$(ls -A '$B/mint')\" && tail -1 '$B/markers_int.log'"
# The benchmarks and the stress, stopped together (one wait for all): each prints what it
# measured, says how far it got on stderr, exits 130; a trace it writes is whole. (bench
# render, runtime, live and track stop the same way, app/stop_signal.hpp; left out here for time.)
stop_together() {  # stop_together SECONDS NAME=COMMAND...: runs each NAME into $B/NAME.{out,err}, then SIGINT to all
  local pids=() spec
  for spec in "${@:2}"; do
    bash -c "exec ${spec#*=}" >"$B/${spec%%=*}.out" 2>"$B/${spec%%=*}.err" &
    pids+=($!)
  done
  local pid
  for pid in "${pids[@]}"; do wait_for_handlers "$pid"; done
  sleep "$1"
  kill -INT "${pids[@]}"
  local i=0
  for spec in "${@:2}"; do
    wait "${pids[$i]}"
    echo "exit $?" >>"$B/${spec%%=*}.err"
    i=$((i + 1))
  done
}
stop_together 3 "stress='$ARFLUID' stress --duration 60" "bmesh='$ARFLUID' bench mesh --repeats 100000" \
  "bsim='$ARFLUID' bench sim --particles $(printf "1000,%.0s" {1..19})1000 --seconds 0.2" \
  "bpipe='$ARFLUID' bench pipeline --duration 60 --trace '$B/bpipe.json'"
expect stress_sigint 0 "^arfluid: stress: stopped by SIGINT after [1-9][0-9]* cycles, [0-9.]+ s of 60 s$" -- head -1 "$B/stress.err"
expect stress_sigint_exit 0 "^exit 130$" -- tail -1 "$B/stress.err"
expect stress_sigint_figures 0 "^figures: [1-9][0-9]* cycles; .*unaccounted 0; frame order broken 0 times" -- cat "$B/stress.out"
expect bench_mesh_sigint 0 "^arfluid: bench mesh: stopped by SIGINT after 1 of 4 liquids \([1-9][0-9]* timed builds of the last\)$" -- cat "$B/bmesh.err"
expect bench_mesh_sigint_row 0 "^block_10k .* ms \([1-9][0-9]* builds\)$" -- cat "$B/bmesh.out"
expect bench_sim_sigint 0 "^arfluid: bench sim: stopped by SIGINT after ([1-9]|1[0-9]) of 20 particle counts; the rows above are complete" -- cat "$B/bsim.err"
expect bench_sim_sigint_rows 0 "^ +10[0-9][0-9] +[0-9.]+ " -- cat "$B/bsim.out"
expect bench_pipeline_sigint 0 "^arfluid: bench pipeline: stopped by SIGINT after [0-9.]+ s of 60 s" -- cat "$B/bpipe.err"
expect bench_pipeline_sigint_summary 0 "^summary: " -- cat "$B/bpipe.out"
expect bench_pipeline_sigint_trace_whole 0 "" -- bash -c "head -c 60 '$B/bpipe.json' | grep -q traceEvents && test \"\$(tail -c 3 '$B/bpipe.json')\" = ']}' &&
  ! ls -A '$B' | grep -q '\.tmp$'"
expect benches_sigint_exit 0 "^130 130 130 $" -- bash -c "for f in bmesh bsim bpipe; do tail -1 '$B/'\$f.err | cut -d' ' -f2; done | tr '\n' ' '"
# Progress on a terminal (a pseudo-terminal from script(1)): steps done, rate, time left.
# ARFLUID_PROGRESS_AFTER=0 shows it at once instead of after 2 s, so the checks stay short.
if command -v script >/dev/null; then
  expect sim_progress_on_terminal 124 "sim: step [0-9]+/1000000 \([0-9]+%\), [0-9.]+ steps/s, [0-9]+ s left" -- \
    script -qec "ARFLUID_PROGRESS_AFTER=0 timeout -s INT 1.5 '$ARFLUID' sim --scene '$B/good.yaml' --steps 1000000 --dump-every 1000 --out '$B/sim_tty'" /dev/null
  expect markers_progress_on_terminal 0 "markers: drawing the world board and tool sheets, step 1 of 3, .*markers: encoding and writing .*/tty.png \([0-9]+x[0-9]+ px\), step 2 of 3, .*tty_tool.png .*step 3 of 3" -- \
    script -qec "ARFLUID_PROGRESS_AFTER=0 '$ARFLUID' markers --out '$B/tty.png'" /dev/null
  expect calibrate_progress_on_terminal 0 "calibrate: [1-9][0-9]* frames, [0-9.]+ frames/s, [1-9][0-9]* views.*calibrate: solving for the camera from 18 views, [0-9.]+ s" -- \
    bash -c "script -qec \"ARFLUID_PROGRESS_AFTER=0 '$ARFLUID' calibrate --input synthetic:charuco --out '$B/tty.yaml'\" /dev/null | tr '\n' ' '"
else
  echo "skip *_progress_on_terminal: no script(1) to give a pseudo-terminal"
fi
expect markers_no_progress_off_terminal 0 "" -- bash -c "out=\$(ARFLUID_PROGRESS_AFTER=0 '$ARFLUID' markers --out '$B/quiet.png' 2>&1);
  test \$(wc -l <<<\"\$out\") -eq 1 && ! grep -q 'step 1 of 3' <<<\"\$out\" && ! grep -q \$'\\r' <<<\"\$out\""

# A non-empty --out is refused unless --overwrite, which removes only the run's own files.
mkdir -p "$B/busy" && echo keep >"$B/busy/notes.txt" && echo old >"$B/busy/particles_000099.csv"
expect sim_out_not_empty 2 "busy: --out is not empty \(2 entries, e\.g\. .*\); pass --overwrite" -- \
  "$ARFLUID" sim --scene "$B/good.yaml" --steps 1 --out "$B/busy"
expect sim_overwrite 0 "removed 1 files of an earlier run" -- "$ARFLUID" sim --scene "$B/good.yaml" --steps 1 --out "$B/busy" --overwrite
expect sim_overwrite_keeps_others 0 "^notes.txt particles_000000.csv particles_000001.csv $" -- bash -c "ls -A '$B/busy' | tr '\n' ' '"
expect run_out_not_empty 2 "busy: --out is not empty .*--overwrite" -- "$ARFLUID" run --headless --out "$B/busy" --duration 0.1
expect bench_track_frames_not_empty 2 "busy: --save-frames is not empty .*--overwrite" -- \
  "$ARFLUID" bench track --input synthetic:still --frames 2 --save-frames "$B/busy"
expect bench_track_frames_device 2 "^arfluid: /dev/full: --save-frames exists and is not a directory$" -- \
  "$ARFLUID" bench track --input synthetic:still --frames 2 --save-frames /dev/full
expect bench_track_seed_zero 2 "--seed: Value 0 not in range" -- "$ARFLUID" bench track --input synthetic:still --frames 2 --seed 0
expect bench_track_seed_prints 0 "noise 2\.0 grey levels \(seed 7\)" -- "$ARFLUID" bench track --input synthetic:still --frames 2 --seed 7
expect run_mesh_thread_bad 2 "--mesh-thread: bogus not in \{on,off,auto\}" -- "$ARFLUID" run --headless --out "$B/never" --mesh-thread bogus
expect run_mesh_thread_says_so 0 "built on the mesh thread" -- "$ARFLUID" run --headless --out "$B/mt" --realtime --mesh-thread on --frames 20 --width 320 --height 240
mkdir "$B/saved" && ln -s ../t/real "$B/saved/still_000000.png"
expect bench_track_frame_link 2 "still_000000.png: cannot write the frame: is a symbolic link" -- \
  "$ARFLUID" bench track --input synthetic:still --frames 2 --save-frames "$B/saved" --overwrite
expect bench_track_frames_whole 0 "^still_000000.png still_000001.png $" -- bash -c \
  "rm '$B/saved/still_000000.png' && '$ARFLUID' bench track --input synthetic:still --frames 2 --save-frames '$B/saved' >/dev/null &&
   ls -A '$B/saved' | tr '\n' ' '"
mkdir "$B/vid" && ln -s ../t/real "$B/vid/run.mp4"
expect run_video_link 2 "run.mp4: cannot write the video: is a symbolic link" -- \
  "$ARFLUID" run --headless --out "$B/vid" --overwrite --duration 0.1 --width 640 --height 480
expect run_video_link_nothing_left 0 "^run.mp4 $" -- bash -c "ls -A '$B/vid' | tr '\n' ' '"

# Strict numbers: NaN, infinity, overflow, a negative count, a fraction for a count,
# junk after the number, out of range; each named with the value as typed.
num() {  # num NAME COMMAND...: exit 2 with "--option: 'value' is ..." on one line
  expect "num_$1" 2 "^arfluid: --[a-z-]+: '[^']*'.* is (not a (whole )?number|out of range); wanted " -- "${@:2}"
}
num track_fps_nan "$ARFLUID" track --fps nan --out "$B/n.csv"
num track_fps_zero "$ARFLUID" track --fps 0 --out "$B/n.csv"
num track_frames_negative "$ARFLUID" track --frames -1 --out "$B/n.csv"
num track_frames_overflow "$ARFLUID" track --frames 99999999999999999999 --out "$B/n.csv"
num track_duration_inf "$ARFLUID" track --duration inf --out "$B/n.csv"
num track_duration_nan "$ARFLUID" track --duration nan --out "$B/n.csv"
num track_width_tiny "$ARFLUID" track --width 7 --height 5 --out "$B/n.csv"
num track_width_huge "$ARFLUID" track --width 100000 --height 100000 --out "$B/n.csv"
num track_noise_nan "$ARFLUID" track --noise nan --out "$B/n.csv"
num track_blur_huge "$ARFLUID" track --blur 1000000 --out "$B/n.csv"
num sim_steps_overflow "$ARFLUID" sim --scene "$B/good.yaml" --steps 99999999999999999999 --out "$B/n"
num sim_steps_negative "$ARFLUID" sim --scene "$B/good.yaml" --steps -1 --out "$B/n"
num sim_steps_fraction "$ARFLUID" sim --scene "$B/good.yaml" --steps 1.5 --out "$B/n"
num sim_dump_every_junk "$ARFLUID" sim --scene "$B/good.yaml" --steps 1 --dump-every 2x --out "$B/n"
num mesh_spacing_nan "$ARFLUID" mesh --particles "$B/p.csv" --out "$B/n.ply" --spacing nan
num mesh_cell_size_inf "$ARFLUID" mesh --particles "$B/p.csv" --out "$B/n.ply" --cell-size inf
num mesh_kernel_radius_zero "$ARFLUID" mesh --particles "$B/p.csv" --out "$B/n.ply" --kernel-radius 0
num mesh_iso_nan "$ARFLUID" mesh --particles "$B/p.csv" --out "$B/n.ply" --iso nan
num mesh_taubin_negative "$ARFLUID" mesh --particles "$B/p.csv" --out "$B/n.ply" --taubin-steps -1
num mesh_min_component_negative "$ARFLUID" mesh --particles "$B/p.csv" --out "$B/n.ply" --min-component-triangles -1
num mesh_min_component_exponent "$ARFLUID" mesh --particles "$B/p.csv" --out "$B/n.ply" --min-component-triangles 1e3
num markers_dpi_nan "$ARFLUID" markers --dpi nan --out "$B/n.png"
num markers_dpi_overflow "$ARFLUID" markers --dpi 1e999 --out "$B/n.png"
num markers_squares_x_one "$ARFLUID" markers --charuco --squares-x 1 --out "$B/n.png"
num markers_square_length_nan "$ARFLUID" markers --charuco --square-length nan --out "$B/n.png"
num calibrate_views_huge "$ARFLUID" calibrate --input synthetic:charuco --views 1000000000 --out "$B/n.yaml"
num calibrate_min_corners_nan "$ARFLUID" calibrate --input synthetic:charuco --min-corners nan --out "$B/n.yaml"
num calibrate_marker_length_negative "$ARFLUID" calibrate --input synthetic:charuco --marker-length -1 --out "$B/n.yaml"
num render_frames_negative "$ARFLUID" render --mesh x.ply --calib x.yaml --cam-pose 0,0,0,1,0,0,0 --background synthetic --out "$B/n.png" --window --frames -1
num run_duration_negative "$ARFLUID" run --headless --out "$B/n" --duration -1
num run_fps_inf "$ARFLUID" run --headless --out "$B/n" --fps inf
num run_width_tiny "$ARFLUID" run --headless --out "$B/n" --width 7
num run_sim_threads_zero "$ARFLUID" run --headless --out "$B/n" --sim-threads 0
num run_frames_below_endless "$ARFLUID" run --headless --out "$B/n" --frames -5
num run_reconnect_nan "$ARFLUID" run --headless --out "$B/n" --reconnect nan
num demo_duration_nan "$ARFLUID" demo --duration nan
num stress_duration_nan "$ARFLUID" stress --duration nan
num stress_seed_negative "$ARFLUID" stress --seed -1
num stress_width_tiny "$ARFLUID" stress --width 10
num bench_sim_particles_few "$ARFLUID" bench sim --particles 1000,5
num bench_sim_seconds_inf "$ARFLUID" bench sim --seconds inf
num bench_sim_warmup_negative "$ARFLUID" bench sim --warmup -1
num bench_sim_warmup_nan "$ARFLUID" bench sim --warmup nan
num bench_mesh_threads_negative "$ARFLUID" bench mesh --threads -1
num bench_stage_rate_zero "$ARFLUID" bench stage --rate 0
num bench_stage_mesh_every_zero "$ARFLUID" bench stage --mesh-every 0
num bench_render_frames_zero "$ARFLUID" bench render --frames 0
num bench_live_fps_nan "$ARFLUID" bench live --fps nan
num bench_runtime_items_overflow "$ARFLUID" bench runtime --items 99999999999999999999
num bench_pipeline_sim_rate_zero "$ARFLUID" bench pipeline --sim-rate 0
expect num_message_cut_short 2 "--steps: '1$(printf '0%.0s' {1..36})\.\.\.' \(400 characters\) is out of range" -- \
  "$ARFLUID" sim --scene "$B/good.yaml" --out "$B/n" --steps "1$(printf '0%.0s' {1..399})"
expect num_fine_values_pass 0 "" -- "$ARFLUID" mesh --particles "$B/p.csv" --out "$B/ok.ply" --spacing +0.01 --iso 0.5 --min-component-triangles 0
expect num_render_pose_nan 2 "--cam-pose: 'nan' is not a finite number" -- \
  "$ARFLUID" render --mesh x.ply --calib "$ROOT/calib/synthetic_1280x720.yaml" --cam-pose 0,0,nan,1,0,0,0 --background synthetic --out "$B/n.png"
expect num_render_tank_overflow 2 "--tank: '1e999' is not a finite number" -- \
  "$ARFLUID" render --mesh "$B/ok.ply" --calib "$ROOT/calib/synthetic_1280x720.yaml" --cam-pose 0,0,0.5,1,0,0,0 --background synthetic --tank 0,0,0,1,1,1e999 --out "$B/n.png"

# Options that would do nothing, and commands that do not exist.
expect render_frames_needs_window 2 "--frames requires --window" -- \
  "$ARFLUID" render --mesh x.ply --calib x.yaml --cam-pose 0,0,0,1,0,0,0 --background synthetic --out "$B/n.png" --frames 3
expect render_vsync_needs_window 2 "--vsync requires --window" -- \
  "$ARFLUID" render --mesh x.ply --calib x.yaml --cam-pose 0,0,0,1,0,0,0 --background synthetic --out "$B/n.png" --vsync off
expect run_frames_not_synthetic 2 "^arfluid: --frames: applies only to the synthetic source" -- \
  "$ARFLUID" run --input "$B/none/%04d.png" --calib "$ROOT/calib/synthetic_1280x720.yaml" --frames 10 --headless --out "$B/n"
expect run_frames_and_duration 2 "^arfluid: --frames: and --duration both set the run's length" -- \
  "$ARFLUID" run --frames 10 --duration 1 --headless --out "$B/n"
expect track_noise_not_synthetic 2 "^arfluid: --noise: applies only to the synthetic source" -- \
  "$ARFLUID" track --input "$B/none.mp4" --calib "$ROOT/calib/synthetic_1280x720.yaml" --noise 2 --out "$B/n.csv"
# --width/--height/--fps that a file source cannot honour: refused, naming the source, before anything is written.
expect run_width_video 2 "^arfluid: --width: applies only to a camera or the synthetic source; $B/clip.mp4 is a video and keeps its own frame size" -- \
  "$ARFLUID" run --input "$B/clip.mp4" --calib "$ROOT/calib/synthetic_1280x720.yaml" --width 640 --headless --out "$B/n"
expect run_fps_video 2 "^arfluid: --fps: applies only to a camera, an image sequence or the synthetic source; .*clip.mp4 is a video" -- \
  "$ARFLUID" run --input "$B/clip.mp4" --calib "$ROOT/calib/synthetic_1280x720.yaml" --fps 10 --headless --out "$B/n"
expect track_height_folder 2 "^arfluid: --height: applies only to a camera or the synthetic source; $B/t/dir is a folder of images" -- \
  "$ARFLUID" track --input "$B/t/dir" --calib "$ROOT/calib/synthetic_1280x720.yaml" --height 480 --out "$B/n.csv"
expect track_width_pattern 2 "^arfluid: --width: .* $B/none/%04d.png is an image sequence" -- \
  "$ARFLUID" track --input "$B/none/%04d.png" --calib "$ROOT/calib/synthetic_1280x720.yaml" --width 640 --out "$B/n.csv"
expect track_frames_and_duration 2 "^arfluid: --frames: and --duration both" -- "$ARFLUID" track --frames 10 --duration 1 --out "$B/n.csv"
expect calibrate_views_not_camera 2 "^arfluid: --views: applies only to a camera; .* is calibrated from every frame it holds$" -- \
  "$ARFLUID" calibrate --input synthetic:charuco --views 10 --out "$B/n.yaml"
expect bench_live_rounds_needs_compare 2 "--rounds requires --compare-trace" -- "$ARFLUID" bench live --rounds 2
expect bench_live_compare_one_scene 2 "^arfluid: --scene: --compare-trace measures one load" -- \
  "$ARFLUID" bench live --compare-trace --scene "$B/good.yaml" --scene "$B/good.yaml"
expect demo_trace_empty 2 "^arfluid: --trace: an empty name" -- "$ARFLUID" demo --trace ""
expect sim_out_empty 2 "^arfluid: --out: an empty name" -- "$ARFLUID" sim --scene "$B/good.yaml" --steps 1 --out ""
expect unknown_command_named 2 "^arfluid: unknown command 'frob'$" -- "$ARFLUID" frob a b
expect unknown_bench_named 2 "^arfluid: unknown command 'bench frob'$" -- "$ARFLUID" bench frob

# Scene files: duplicate keys, values outside the sane range (with the range),
# more particles than the machine holds (with the figure), unreadable files.
scene_bad() {  # scene_bad NAME PATTERN EXTRA_LINES
  bad_scene "$1" "$3"
  expect "scene_$1" 2 "^arfluid: $B/$1.yaml: $2" -- "$ARFLUID" sim --scene "$B/$1.yaml" --steps 1 --out "$B/n"
}
scene_bad duplicate_key "container: given twice" "container: { min: [0, 0, 0], max: [1, 1, 1] }"
scene_bad duplicate_nested_key "fluid.stiffness: given twice" "fluid: { stiffness: 100, stiffness: 200 }"
scene_bad stiffness_huge "fluid.stiffness: 1e\+30 is outside the sane range [0-9.e+]+ to [0-9.e+]+ \(0.001 to 1000 times the default" "fluid: { stiffness: 1.0e30 }"
scene_bad smoothing_tiny "fluid.smoothing_radius: 1e-06 is outside the sane range 0.02 to 0.1" "fluid: { smoothing_radius: 1.0e-6 }"
scene_bad viscosity_huge "fluid.viscosity_linear: 1e\+20 is outside the sane range" "fluid: { viscosity_linear: 1.0e20 }"
scene_bad substeps_huge "fluid.max_substeps: 1e\+05 is outside the sane range 1 to 1000" "fluid: { max_substeps: 100000 }"
scene_bad passes_many "fluid.relaxation_passes: must be 1, 2, 3 or 4" "fluid: { relaxation_passes: 7 }"
scene_bad passes_fraction "fluid.relaxation_passes: expected a whole number" "fluid: { relaxation_passes: 1.5 }"
scene_bad rate_huge "rate: 1e\+300 is outside the sane range 1 to 1e\+05 steps per second" "rate: 1.0e300"
scene_bad rate_nan "rate: expected a finite number" "rate: .nan"
scene_bad gravity_huge "gravity: 1e\+05 is outside the sane range 0 to 1000" "gravity: [0, 0, -1.0e5]"
scene_bad position_far "solids\[0\].position\[0\]: 1e\+30 is outside the sane range -1e\+04 to 1e\+04 m" "solids:
  - { type: sphere, radius: 0.01, position: [1.0e30, 0, 0] }"
scene_bad radius_huge "solids\[0\].radius: 1e\+09 is outside the sane range 0 to 100 m" "solids:
  - { type: sphere, radius: 1.0e9 }"
printf '%%YAML:1.0\n---\nparticle_spacing: 0.0001\ncontainer: { min: [0, 0, 0], max: [1, 1, 1] }\nblocks:\n  - { min: [0, 0, 0], max: [1, 1, 1] }\n' >"$B/huge.yaml"
expect scene_memory 2 "huge.yaml: blocks: about 1e\+12 particles at particle_spacing 0.0001 m need about [0-9.e+]+ GB; this machine has" -- \
  "$ARFLUID" sim --scene "$B/huge.yaml" --steps 1 --out "$B/n"
: >"$B/empty.yaml"
# bench sim's counts, against this machine's memory before anything is allocated (20 million
# particles need about 30 GB: refused where 80 % of the memory is less).
if [[ $(awk '/^MemTotal:/ {print ($2 * 1024 * 0.8 < 3e10)}' /proc/meminfo) == 1 ]]; then
  expect bench_sim_memory 2 "^arfluid: --particles: about 2e\+07 particles need about 30 GB; this machine has [0-9.]+ GB \(at most 5e\+07 particles\): use a smaller count$" -- \
    "$ARFLUID" bench sim --particles 1000,20000000
else
  echo "skip bench_sim_memory: this machine holds 20 million particles (over 37.5 GB of memory)"
fi
expect scene_empty 2 "empty.yaml: the scene file is empty" -- "$ARFLUID" sim --scene "$B/empty.yaml" --steps 1 --out "$B/n"
printf '%%YAML:1.0\n---\na: {b: 1\nc: 2\n' >"$B/syntax.yaml"
expect scene_syntax_line 2 "syntax.yaml: malformed scene file: line [0-9]+: " -- "$ARFLUID" sim --scene "$B/syntax.yaml" --steps 1 --out "$B/n"
head -c 64 /dev/urandom | tr '\n' x >"$B/binary.yaml"
expect scene_binary 2 "binary.yaml: malformed scene file: " -- "$ARFLUID" sim --scene "$B/binary.yaml" --steps 1 --out "$B/n"
expect scene_directory 2 "$B: is a directory, not a scene file" -- "$ARFLUID" sim --scene "$B" --steps 1 --out "$B/n"
expect scene_device 2 "/dev/null: is not a regular file" -- "$ARFLUID" mesh --particles "$B/p.csv" --out "$B/n.ply" --scene /dev/null
expect scene_bad_nothing_written 0 "" -- test ! -e "$B/n"
# Any other input given a folder or a device: named as such, not as what a parser made of it.
expect csv_directory 2 "$B/t/dir: is a directory, not a particles CSV" -- "$ARFLUID" mesh --particles "$B/t/dir" --out "$B/n.ply"
expect ply_device 2 "/dev/zero: is not a regular file" -- \
  "$ARFLUID" render --mesh /dev/zero --calib "$ROOT/calib/synthetic_1280x720.yaml" --cam-pose 0,0,0.5,1,0,0,0 --background synthetic --out "$B/n.png"
expect background_directory 2 "$B/t/dir: is a directory, not a background image" -- \
  "$ARFLUID" render --mesh x.ply --calib "$ROOT/calib/synthetic_1280x720.yaml" --cam-pose 0,0,0.5,1,0,0,0 --background "$B/t/dir" --out "$B/n.png"

# Calibration and markers files: NaN, absurd sizes, empty, a directory.
cal="$ROOT/calib/synthetic_1280x720.yaml"
sed 's/data: \[ 0., 0., 0., 0., 0. \]/data: [ .nan, 0., 0., 0., 0. ]/' "$cal" >"$B/cal_nan_dist.yaml"
expect calib_nan_distortion 2 "cal_nan_dist.yaml: 'distortion_coefficients' holds a NaN" -- "$ARFLUID" track --calib "$B/cal_nan_dist.yaml" --frames 1 --out "$B/n.csv"
sed 's/image_width: 1280/image_width: 1000000000/' "$cal" >"$B/cal_wide.yaml"
expect calib_huge_width 2 "cal_wide.yaml: image_width and image_height must be 1 to 16384 pixels" -- "$ARFLUID" track --calib "$B/cal_wide.yaml" --frames 1 --out "$B/n.csv"
echo "not a video" >"$B/bad.mp4"
expect video_corrupt_one_line 2 "^arfluid: .*bad.mp4: cannot open video \(unknown format or corrupt\)$" -- bash -c \
  "out=\$('$ARFLUID' track --input '$B/bad.mp4' --calib '$cal' --out '$B/n.csv' 2>&1); rc=\$?; echo \"\$out\"; test \$(wc -l <<<\"\$out\") -eq 1 && exit \$rc"
expect calib_empty 2 "empty.yaml: the calibration file is empty" -- "$ARFLUID" track --calib "$B/empty.yaml" --frames 1 --out "$B/n.csv"
expect calib_directory 2 ": is a directory, not a calibration file" -- "$ARFLUID" track --calib "$B/t/dir" --frames 1 --out "$B/n.csv"
sed 's/marker_length: 0.05/marker_length: .nan/' "$ROOT/calib/markers.yaml" >"$B/m_nan.yaml"
expect markers_nan_length 2 "m_nan.yaml: 'world_board.marker_length' must be a length above 0 and at most 10 m, got nan" -- \
  "$ARFLUID" markers --markers "$B/m_nan.yaml" --out "$B/n.png"
sed '0,/marker_length: 0.05/s//marker_length: 5/' "$ROOT/calib/markers.yaml" >"$B/m_big.yaml"
expect markers_sheet_too_big 2 "m_big.yaml \(world_board\): the sheet would be [0-9.e+]+ x [0-9.e+]+ px .* at 2400 dpi; at most 32000 px" -- \
  "$ARFLUID" markers --markers "$B/m_big.yaml" --dpi 2400 --out "$B/n.png"
expect markers_empty 2 "empty.yaml: the markers file is empty" -- "$ARFLUID" markers --markers "$B/empty.yaml" --out "$B/n.png"
expect markers_bad_nothing_written 0 "" -- test ! -e "$B/n.png"

# Particle CSV rows: too many fields, repeated or unnamed header columns, overflow.
printf 'id,x,y,z\n0,0,0,0\n1,0.01,0,0,7\n' >"$B/long_row.csv"
expect csv_long_row 2 "long_row.csv: line 3: 5 fields, but the header has 4" -- "$ARFLUID" mesh --particles "$B/long_row.csv" --out "$B/n.ply"
printf 'id,x,y,z,x\n0,0,0,0,0\n' >"$B/dup_col.csv"
expect csv_duplicate_column 2 "dup_col.csv: line 1: column 'x' appears twice in the header" -- "$ARFLUID" mesh --particles "$B/dup_col.csv" --out "$B/n.ply"
printf 'id,x,y,z\n0,0,0,1e999\n' >"$B/overflow.csv"
expect csv_overflow 2 "overflow.csv: line 2: column z" -- "$ARFLUID" mesh --particles "$B/overflow.csv" --out "$B/n.ply"
printf 'id,x,y,z\n0,0,0,0\n99999999999999999999,0.01,0,0\n' >"$B/id_overflow.csv"
expect csv_id_overflow 2 "id_overflow.csv: line 3: column id: '99999999999999999999' is not a whole number from 0 to 4294967295" -- \
  "$ARFLUID" mesh --particles "$B/id_overflow.csv" --out "$B/n.ply"
printf 'id,x,y,z,vx,vy,vz\n0,0,0,0,0,nan,0\n1,0.01,0,0,0,0,0\n' >"$B/v_nan.csv"
expect csv_velocity_nan 2 "v_nan.csv: line 2: column vy: 'nan' is not a finite number" -- "$ARFLUID" mesh --particles "$B/v_nan.csv" --out "$B/n.ply"
expect csv_bad_nothing_written 0 "" -- test ! -e "$B/n.ply"

# Calibrations no lens makes: one line naming the file and the range, before any frame.
cal=$ROOT/calib/synthetic_1280x720.yaml
sed -e 's/data: \[ 900., 0., 639.5, 0., 900./data: [ 1.0e+300, 0., 639.5, 0., 1.0e+300/' "$cal" >"$B/cal_f.yaml"
expect calib_focal_huge 2 "cal_f.yaml: focal length 1e\+300 px in 'camera_matrix' is outside 64 to 64000 px" -- \
  "$ARFLUID" track --input synthetic --calib "$B/cal_f.yaml" --frames 1 --out "$B/n.csv"
sed -e 's/data: \[ 0., 0., 0., 0., 0. \]/data: [ 1e30, 0., 0., 0., 0. ]/' "$cal" >"$B/cal_k.yaml"
expect calib_distortion_huge 2 "cal_k.yaml: distortion coefficient 1 of 'distortion_coefficients' is 1e\+30, outside -1000 to 1000" -- \
  "$ARFLUID" track --input synthetic --calib "$B/cal_k.yaml" --frames 1 --out "$B/n.csv"
sed -e 's/639.5, 0., 900., 359.5/639.5, 0., 900., 5000./' "$cal" >"$B/cal_c.yaml"
expect calib_principal_point_off 2 "cal_c.yaml: principal point \(639.5, 5000\) in 'camera_matrix' is outside" -- \
  "$ARFLUID" run --calib "$B/cal_c.yaml" --frames 1 --headless --out "$B/n_run"
expect calib_bad_nothing_written 0 "" -- test ! -e "$B/n.csv" -a ! -e "$B/n_run"
rm -rf "$B"

echo "$passes passed, $fails failed"
[[ $fails -eq 0 ]]
