# `arfluid render` (sourced by cli_contract.sh): one frame renders to a PNG,
# over an image or the synthetic camera's picture of the board; bad or missing
# inputs exit 2 naming the file or option; a failed run leaves an existing
# output untouched; --window without a display falls back to offscreen with a
# message.
render_dir=$(mktemp -d)
cat >"$render_dir/calib.yaml" <<'YAML'
%YAML:1.0
---
image_width: 160
image_height: 120
camera_matrix: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 150., 0., 80., 0., 150., 60., 0., 0., 1. ]
distortion_coefficients: !!opencv-matrix
   rows: 1
   cols: 5
   dt: d
   data: [ 0., 0., 0., 0., 0. ]
YAML
# Binary PPM backgrounds (OpenCV reads them): the calibration's size and a wrong one.
{ printf 'P6\n160 120\n255\n'; head -c $((160 * 120 * 3)) /dev/urandom; } >"$render_dir/bg.ppm"
{ printf 'P6\n100 100\n255\n'; head -c $((100 * 100 * 3)) /dev/urandom; } >"$render_dir/bg_small.ppm"
echo "not an image" >"$render_dir/bg_text.png"
# A tetrahedron 0.5 m in front of the camera (world = camera frame with the identity pose).
cat >"$render_dir/tet.ply" <<'PLY'
ply
format ascii 1.0
element vertex 4
property float x
property float y
property float z
element face 4
property list uchar int vertex_indices
end_header
0 -0.1 0.5
-0.1 0.08 0.5
0.1 0.08 0.5
0 0 0.6
3 0 2 1
3 0 1 3
3 1 2 3
3 2 0 3
PLY
rd=$render_dir
id_pose=0,0,0,1,0,0,0
render_ok=(--mesh "$rd/tet.ply" --calib "$rd/calib.yaml" --cam-pose $id_pose --background "$rd/bg.ppm")

expect render_ok 0 "160x120" -- "$ARFLUID" render "${render_ok[@]}" --out "$rd/out.png" --tank -0.2,-0.2,0.4,0.2,0.2,0.8 --axes --overlay "FPS 1\\nOK"
expect render_ok_png 0 "89 50 4e 47" -- od -An -tx1 -N4 "$rd/out.png"
expect render_missing_mesh_option 2 "--mesh" -- "$ARFLUID" render --calib "$rd/calib.yaml" --cam-pose $id_pose --background "$rd/bg.ppm" --out "$rd/x.png"
expect render_mesh_missing 2 "nope\.ply" -- "$ARFLUID" render --mesh "$rd/nope.ply" --calib "$rd/calib.yaml" --cam-pose $id_pose --background "$rd/bg.ppm" --out "$rd/x.png"
expect render_calib_missing 2 "nocalib\.yaml" -- "$ARFLUID" render --mesh "$rd/tet.ply" --calib "$rd/nocalib.yaml" --cam-pose $id_pose --background "$rd/bg.ppm" --out "$rd/x.png"
expect render_pose_short 2 "--cam-pose.*7" -- "$ARFLUID" render --mesh "$rd/tet.ply" --calib "$rd/calib.yaml" --cam-pose 1,2,3 --background "$rd/bg.ppm" --out "$rd/x.png"
expect render_pose_text 2 "--cam-pose.*'abc'" -- "$ARFLUID" render --mesh "$rd/tet.ply" --calib "$rd/calib.yaml" --cam-pose 0,0,0,abc,0,0,0 --background "$rd/bg.ppm" --out "$rd/x.png"
expect render_pose_not_unit 2 "--cam-pose.*unit norm" -- "$ARFLUID" render --mesh "$rd/tet.ply" --calib "$rd/calib.yaml" --cam-pose 0,0,0,0,0,0,0 --background "$rd/bg.ppm" --out "$rd/x.png"
expect render_bg_missing 2 "nobg\.png" -- "$ARFLUID" render --mesh "$rd/tet.ply" --calib "$rd/calib.yaml" --cam-pose $id_pose --background "$rd/nobg.png" --out "$rd/x.png"
expect render_bg_not_image 2 "bg_text\.png" -- "$ARFLUID" render --mesh "$rd/tet.ply" --calib "$rd/calib.yaml" --cam-pose $id_pose --background "$rd/bg_text.png" --out "$rd/x.png"
expect render_bg_wrong_size 2 "bg_small\.ppm.*100" -- "$ARFLUID" render --mesh "$rd/tet.ply" --calib "$rd/calib.yaml" --cam-pose $id_pose --background "$rd/bg_small.ppm" --out "$rd/x.png"
expect render_tank_bad 2 "--tank" -- "$ARFLUID" render "${render_ok[@]}" --out "$rd/x.png" --tank 1,1,1,0,0,0
expect render_out_dir_missing 2 "no_such_dir/x\.png" -- "$ARFLUID" render "${render_ok[@]}" --out "$rd/no_such_dir/x.png"
expect render_nothing_written 1 "" -- test -e "$rd/x.png"
cp "$rd/out.png" "$rd/before.png"
expect render_fail_keeps_output 2 "bg_small" -- "$ARFLUID" render --mesh "$rd/tet.ply" --calib "$rd/calib.yaml" --cam-pose $id_pose --background "$rd/bg_small.ppm" --out "$rd/out.png"
expect render_output_untouched 0 "" -- cmp "$rd/out.png" "$rd/before.png"
expect render_window_no_display 0 "no display.*offscreen" -- env -u DISPLAY -u WAYLAND_DISPLAY "$ARFLUID" render "${render_ok[@]}" --out "$rd/w.png" --window --frames 3
expect render_window_no_display_png 0 "" -- test -s "$rd/w.png"

# --background synthetic: the synthetic camera's picture of the world board seen
# from --cam-pose (here its default script's first camera pose), so that render
# runs with what ships; tracking that picture finds the board at that pose.
render_root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
synthetic_pose=0.02,-0.12,0.46,0.127217,-0.991652,-0.002675,0.020850
# A tetrahedron on the table beside the board, clear of its markers.
cat >"$rd/beside.ply" <<'PLY'
ply
format ascii 1.0
element vertex 4
property float x
property float y
property float z
element face 4
property list uchar int vertex_indices
end_header
0.15 -0.02 0
0.19 -0.02 0
0.17 0.02 0
0.17 0 0.04
3 0 2 1
3 0 1 3
3 1 2 3
3 2 0 3
PLY
mkdir -p "$rd/synthetic"
synthetic_render=(--mesh "$rd/beside.ply" --calib "$render_root/calib/synthetic_1280x720.yaml" --cam-pose $synthetic_pose --background synthetic)
expect render_synthetic_background 0 "over synthetic -> .*1280x720" -- "$ARFLUID" render "${synthetic_render[@]}" --out "$rd/synthetic/0000.png"
expect render_synthetic_background_tracked 0 "world board in 1" -- "$ARFLUID" track --input "$rd/synthetic/%04d.png" --calib "$render_root/calib/synthetic_1280x720.yaml" --out "$rd/synthetic.csv"
# cam_tx, cam_ty, cam_tz of the first row within 5 mm of the pose drawn.
expect render_synthetic_background_pose 0 "" -- awk -F, 'NR == 2 {
    split("0.02 -0.12 0.46", want, " "); for (i = 1; i <= 3; ++i) { d = $(4 + i) - want[i]; if (d < 0) d = -d; if (d > 0.005) exit 1 }
    ok = 1 } END { exit !ok }' "$rd/synthetic.csv"
expect render_synthetic_markers 0 "over synthetic" -- "$ARFLUID" render "${synthetic_render[@]}" --markers "$render_root/calib/markers.yaml" --out "$rd/synthetic_markers.png"
expect render_markers_without_synthetic 2 "--markers.*--background synthetic" -- "$ARFLUID" render "${render_ok[@]}" --markers "$render_root/calib/markers.yaml" --out "$rd/x.png"
expect render_synthetic_wrong_calib 2 "nocalib\.yaml" -- "$ARFLUID" render --mesh "$rd/beside.ply" --calib "$rd/nocalib.yaml" --cam-pose $synthetic_pose --background synthetic --out "$rd/x.png"
rm -rf "$render_dir"

# `arfluid bench render`: a short run prints both modes and the device; bad --frames is named.
expect bench_render_runs 0 "^pipelined +3 +[0-9.]+ +[0-9.]+ ms" -- "$ARFLUID" bench render --frames 3
expect bench_render_frames_text 2 "--frames" -- "$ARFLUID" bench render --frames many
expect bench_render_frames_zero 2 "--frames" -- "$ARFLUID" bench render --frames 0
