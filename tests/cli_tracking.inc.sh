# Tracking stage CLI checks (sourced by cli_contract.sh): arfluid track,
# markers and calibrate — the contract's CSV, the ChArUco board printed and
# filmed by the synthetic camera, and bad input naming itself with exit 2 while
# keeping what was written.
T=$(mktemp -d)
ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)

expect track_synthetic 0 "10 frames from synthetic camera" -- "$ARFLUID" track --input synthetic --frames 10 --out "$T/p.csv"
expect track_synthetic_blurred 0 "5 frames from synthetic camera .*tool in 5" -- "$ARFLUID" track --input synthetic --frames 5 --noise 2 --blur 0.8 --out "$T/f.csv"
# The stirring script through 1/60 s exposures: the board is found in every frame.
expect track_synthetic_stir 0 "20 frames from synthetic camera .*world board in 20" -- "$ARFLUID" track --input synthetic:stir --frames 20 --out "$T/s.csv"
# Through a lens with distortion (the synthetic camera films through --calib), and without motion blur.
expect track_synthetic_distorted 0 "30 frames from synthetic camera .*world board in 30, tool in 30" -- "$ARFLUID" track --input synthetic --frames 30 --calib "$ROOT/calib/synthetic_1280x720_distorted.yaml" --out "$T/d.csv"
expect track_synthetic_no_exposure 0 "10 frames from synthetic camera .*tool in 10" -- "$ARFLUID" track --input synthetic:stir --frames 10 --exposure 0 --out "$T/e.csv"
expect track_exposure_not_synthetic 2 "--exposure: applies only to the synthetic source" -- "$ARFLUID" track --input 0 --exposure 0.01 --calib "$ROOT/calib/webcam_640x480.yaml" --out "$T/e2.csv"
expect track_csv_header 0 "^frame,t,world_found,tool_found,cam_tx,cam_ty,cam_tz,cam_qw,cam_qx,cam_qy,cam_qz,raw_tx,raw_ty,raw_tz,raw_qw,raw_qx,raw_qy,raw_qz,tool_tx,tool_ty,tool_tz,tool_qw,tool_qx,tool_qy,tool_qz$" -- head -n 1 "$T/p.csv"
expect track_csv_rows 0 "^11$" -- bash -c "wc -l < '$T/p.csv'"
expect track_csv_found 0 "^9,0.300000,1,1,[-0-9.]+(,[-0-9.]+){20}$" -- tail -n 1 "$T/p.csv"
expect track_camera_missing 2 "camera 9: cannot open camera" -- "$ARFLUID" track --input 9 --calib "$ROOT/calib/webcam_640x480.yaml" --out "$T/c.csv"
expect track_video_missing 2 "$T/none.mp4: video file not found" -- "$ARFLUID" track --input "$T/none.mp4" --calib "$ROOT/calib/webcam_640x480.yaml" --out "$T/v.csv"
expect track_calib_wrong_size 2 "webcam_640x480.yaml.*1280x720 but the calibration is for 640x480" -- "$ARFLUID" track --input synthetic --calib "$ROOT/calib/webcam_640x480.yaml" --out "$T/w.csv"
sed 's/DICT_4X4_50/DICT_4X4_51/' "$ROOT/calib/markers.yaml" > "$T/bad_markers.yaml"
expect track_markers_bad_dictionary 2 "bad_markers.yaml: unknown dictionary 'DICT_4X4_51'" -- "$ARFLUID" track --markers "$T/bad_markers.yaml" --frames 2 --out "$T/m.csv"
expect track_calib_missing 2 "--calib" -- "$ARFLUID" track --input "$T/none.mp4" --out "$T/n.csv"

# A sequence that breaks at its fifth frame: exit 2 naming that frame, four rows kept.
expect markers_sheet 0 "wrote $T/sheet.png .* and $T/sheet_tool.png" -- "$ARFLUID" markers --markers "$ROOT/calib/markers.yaml" --out "$T/sheet.png" --dpi 100
if [[ -f $T/sheet.png ]]; then
  mkdir -p "$T/seq"
  for i in 0 1 2 3; do cp "$T/sheet.png" "$T/seq/$(printf %04d $i).png"; done
  echo "not an image" > "$T/seq/0004.png"
  cp "$T/sheet.png" "$T/seq/0005.png"
  size=$("$ARFLUID" markers --out "$T/sheet2.png" --dpi 100 | sed -E 's/^[^(]*\(([0-9]+)x([0-9]+) px.*/\1 \2/')
  read -r w h <<<"$size"
  sed -e "s/image_width: 1280/image_width: $w/" -e "s/image_height: 720/image_height: $h/" \
    "$ROOT/calib/synthetic_1280x720.yaml" > "$T/sheet_calib.yaml"
  expect track_sequence_corrupt 2 "0004.png: cannot decode image" -- "$ARFLUID" track --input "$T/seq/%04d.png" --fps 10 --calib "$T/sheet_calib.yaml" --out "$T/s.csv"
  expect track_sequence_rows_kept 0 "^5$" -- bash -c "wc -l < '$T/s.csv'"
  expect track_sequence_last_row 0 "^3,0.300000," -- tail -n 1 "$T/s.csv"
fi
expect markers_bad_dictionary 2 "unknown dictionary 'DICT_4X4_51'" -- "$ARFLUID" markers --markers "$T/bad_markers.yaml" --out "$T/x.png"
mkdir -p "$T/empty"
expect calibrate_no_images 2 "$T/empty: folder holds no images" -- "$ARFLUID" calibrate --input "$T/empty" --out "$T/cal.yaml"
expect calibrate_bad_board 2 "--marker-length" -- "$ARFLUID" calibrate --input "$T/seq" --square-length 0.02 --marker-length 0.03 --out "$T/cal.yaml"

# The ChArUco board that calibrate expects: `markers --charuco` prints it (F.png
# alone), calibrate finds all its 24 corners in the print, and the synthetic
# camera films it from 18 directions so that calibrate recovers the synthetic
# calibration without a camera.
charuco=(--dictionary DICT_5X5_100 --square-length 0.035 --marker-length 0.026)
expect markers_charuco 0 "wrote $T/charuco.png .*ChArUco board DICT_5X5_100 of 7x5 squares.* --square-length 0.035 --marker-length 0.026$" -- "$ARFLUID" markers --charuco "${charuco[@]}" --dpi 100 --out "$T/charuco.png"
expect markers_charuco_png 0 "89 50 4e 47" -- od -An -tx1 -N4 "$T/charuco.png"
expect markers_charuco_no_tool_sheet 1 "" -- test -e "$T/charuco_tool.png"
expect markers_board_option_needs_charuco 2 "--squares-x requires --charuco" -- "$ARFLUID" markers --squares-x 5 --out "$T/y.png"
expect markers_charuco_bad_board 2 "--marker-length" -- "$ARFLUID" markers --charuco --square-length 0.02 --marker-length 0.03 --out "$T/y.png"
mkdir -p "$T/printed" && cp "$T/charuco.png" "$T/printed/"
expect calibrate_finds_printed_board 2 "view 0: 24 corners" -- "$ARFLUID" calibrate --input "$T/printed" "${charuco[@]}" --out "$T/printed.yaml"
expect calibrate_synthetic_charuco 0 "18 views of 18 frames, reprojection error 0\.[0-9]+ px;.* wrote $T/synthetic.yaml" -- "$ARFLUID" calibrate --input synthetic:charuco "${charuco[@]}" --out "$T/synthetic.yaml"

# fx and fy of a calibration file's camera_matrix (OpenCV may wrap its data over lines).
calib_focal() {
  awk '/^camera_matrix:/ {m = 1} m && /data:/ {d = 1} d {s = s " " $0} d && /\]/ {exit}
       END {sub(/.*\[/, "", s); sub(/\].*/, "", s); gsub(/,/, " ", s); split(s, v, " "); print v[1], v[5]}' "$1"
}
focal_within() {  # focal_within CALIB TRUTH PERCENT: fx and fy of CALIB within PERCENT of TRUTH's
  local got want
  got=$(calib_focal "$1")
  want=$(calib_focal "$2")
  echo "fx fy: $got; truth: $want"
  awk -v g="$got" -v w="$want" -v p="$3" 'BEGIN {
    n = split(g, a, " "); split(w, b, " "); if (n != 2) exit 1
    for (i = 1; i <= 2; ++i) { d = a[i] - b[i]; if (d < 0) d = -d; if (!(b[i] > 0) || d > p / 100 * b[i]) exit 1 } }'
}
expect calibrate_synthetic_focal_length 0 "" -- focal_within "$T/synthetic.yaml" "$ROOT/calib/synthetic_1280x720.yaml" 2
expect calibrate_focal_check_can_fail 1 "" -- focal_within "$ROOT/calib/webcam_1280x720.yaml" "$ROOT/calib/synthetic_1280x720.yaml" 1
expect calibrate_synthetic_other_script 2 "synthetic:charuco" -- "$ARFLUID" calibrate --input synthetic:still --out "$T/cal.yaml"
mkdir -p "$T/clean" && cp "$T/sheet.png" "$T/clean/a.png" && cp "$T/sheet.png" "$T/clean/b.png"
expect calibrate_too_few_views 2 "only [0-3] usable ChArUco views" -- "$ARFLUID" calibrate --input "$T/clean" --out "$T/cal.yaml"
expect calibrate_nothing_written 1 "" -- test -e "$T/cal.yaml"
rm -rf "$T"
