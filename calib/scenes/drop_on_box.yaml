%YAML:1.0
---
# A cube of water falls onto a box standing on the floor of a wide tank and
# splashes off its top and sides.
particle_spacing: 0.008
rate: 120
container: { min: [-0.15, -0.15, 0.0], max: [0.15, 0.15, 0.3] }
blocks:
  - { min: [-0.032, -0.032, 0.16], max: [0.032, 0.032, 0.224] }
solids:
  - type: box
    half_extents: [0.05, 0.05, 0.04]
    position: [0.0, 0.0, 0.04]
