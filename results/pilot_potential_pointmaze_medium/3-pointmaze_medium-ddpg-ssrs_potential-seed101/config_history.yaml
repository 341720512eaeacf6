- time: '2026-12-22T02:36:34'
  session: start
  overrides:
  - seed=101
  - shaping.potential_scale=1
  - +experiment=pilot_potential_pointmaze_medium
  env_steps: 0
  code: 77448b7
