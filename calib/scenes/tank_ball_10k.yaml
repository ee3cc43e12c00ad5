%YAML:1.0
---
# The paper's tank (tank_ball.yaml) at 4.3 mm spacing: about 10 000 particles, the live
# benchmark's larger load (arfluid bench live).
# World frame: origin at the board centre, z up out of the board.
# Live runs: the ball rides on the tool, 6 cm behind the marker (on a stick
# below the card), so that a hand holding the card above the tank stirs it.
# Headless runs (arfluid sim): the path below sweeps it through the tank.
particle_spacing: 0.0043
rate: 120
container: { min: [-0.1, -0.05, 0.0], max: [0.1, 0.05, 0.15] }
blocks:
  - { min: [-0.1, -0.05, 0.0], max: [0.1, 0.05, 0.04] }
solids:
  - type: sphere
    radius: 0.02
    attach: tool
    position: [0.0, 0.0, -0.06]
    path:
      - { t: 0.0, position: [-0.07, 0.0, 0.10] }
      - { t: 0.3, position: [-0.07, 0.0, 0.03] }
      - { t: 0.6, position: [0.07, 0.0, 0.03] }
      - { t: 0.9, position: [-0.07, 0.0, 0.03] }
      - { t: 1.2, position: [0.0, 0.0, 0.10] }
