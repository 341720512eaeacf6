- time: '2026-12-22T01:53:09'
  session: start
  overrides:
  - seed=100
  - shaping.potential_scale=10
  - +experiment=pilot_potential_pointmaze_medium
  env_steps: 0
  code: 77448b7
