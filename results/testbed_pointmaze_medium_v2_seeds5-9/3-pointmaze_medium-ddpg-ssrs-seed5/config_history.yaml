- time: '2026-12-24T14:31:42'
  session: start
  overrides:
  - seed=5
  - +experiment=testbed_pointmaze_medium
  - +arm=ssrs_target_0.02
  env_steps: 0
  code: 860d2a6
