- time: '2026-12-24T21:56:04'
  session: start
  overrides:
  - seed=8
  - +experiment=testbed_pointmaze_medium
  - +arm=ssrs_target_0.02
  env_steps: 0
  code: 860d2a6
