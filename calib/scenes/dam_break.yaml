%YAML:1.0
---
# Dam break after Martin & Moyce (1952): a column of width a = 0.1 m and height
# 2a against the back wall (x = 0) of a tank 6a long, released at t = 0.
# Front position z_front/a against t sqrt(2g/a): see src/sim/tests/test_physics.cpp.
particle_spacing: 0.01
rate: 240
container: { min: [0.0, 0.0, 0.0], max: [0.6, 0.1, 0.3] }
blocks:
  - { min: [0.0, 0.0, 0.0], max: [0.1, 0.1, 0.2] }
