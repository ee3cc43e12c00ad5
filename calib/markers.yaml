%YAML:1.0
---
# Default markers (print them with `arfluid markers --markers calib/markers.yaml --out sheet.png`).
# World board: 4x3 markers of 50 mm, 10 mm apart, ids 0..11 (230 x 170 mm, fits A4 landscape).
# Tool: id 30, 50 mm.
dictionary: DICT_4X4_50
world_board:
   markers_x: 4
   markers_y: 3
   marker_length: 0.05
   marker_separation: 0.01
   first_id: 0
tool:
   id: 30
   marker_length: 0.05
