- time: '2026-12-22T02:36:25'
  session: start
  overrides:
  - seed=100
  - shaping.potential_scale=50
  - +experiment=pilot_potential_pointmaze_medium
  env_steps: 0
  code: 77448b7
