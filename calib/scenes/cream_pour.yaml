%YAML:1.0
---
# Cream: a viscoelastic liquid (Clavet 2005 springs with plasticity, strong
# viscosity) poured from a block held above a plate onto a capsule lying across
# it. It piles up and folds instead of splashing.
particle_spacing: 0.008
rate: 120
container: { min: [-0.12, -0.12, 0.0], max: [0.12, 0.12, 0.3] }
blocks:
  - { min: [-0.024, -0.024, 0.12], max: [0.024, 0.024, 0.28] }
solids:
  - type: capsule
    radius: 0.015
    half_length: 0.06
    position: [0.03, 0.0, 0.015]
    rotation: [0.7071068, 0.0, 0.7071068, 0.0]
fluid:
  springs: true
  plasticity: 0.3
  yield_ratio: 0.2
  viscosity_linear: 300
  viscosity_quadratic: 100
  friction: 0.3
