%YAML:1.0
---
# The dam break of issue 18, for timing the solver (arfluid_scene_bench,
# profiling/sim.md): a 1 m cube of water at one end of a tank 4 m long and
# 1.5 m wide (the geometry of SPlisHSPlasH's DamBreakModel: its tank is 4 m x
# 1.5 m, the column 1 m x 1 m x 1 m), released at t = 0. The tank is 3 m high,
# above any splash. Spacing 1/19 m: 19^3 = 6 859 particles; the 91 125-particle
# case is the same file at spacing 1/45 m (arfluid_scene_bench --spacing).
particle_spacing: 0.0526315789
rate: 120
container: { min: [0.0, 0.0, 0.0], max: [4.0, 1.5, 3.0] }
blocks:
  - { min: [0.0, 0.0, 0.0], max: [1.0, 1.0, 1.0] }
