%YAML:1.0
---
# The tank with a ball at about 20 000 particles (spacing 5 mm): what the paper
# could not run in real time. World frame: origin at the board centre, z up.
particle_spacing: 0.005
rate: 120
container: { min: [-0.15, -0.1, 0.0], max: [0.15, 0.1, 0.15] }
blocks:
  - { min: [-0.15, -0.1, 0.0], max: [0.15, 0.1, 0.04] }
solids:
  - type: sphere
    radius: 0.025
    attach: tool
    position: [0.0, 0.0, 0.035]
    path:
      - { t: 0.0, position: [-0.1, 0.0, 0.10] }
      - { t: 0.3, position: [-0.1, 0.0, 0.035] }
      - { t: 0.7, position: [0.1, 0.0, 0.035] }
      - { t: 1.1, position: [-0.1, 0.0, 0.035] }
      - { t: 1.4, position: [0.0, 0.0, 0.10] }
