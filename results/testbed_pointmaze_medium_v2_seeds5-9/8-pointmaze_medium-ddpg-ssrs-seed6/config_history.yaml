- time: '2026-12-24T17:19:19'
  session: start
  overrides:
  - seed=6
  - +experiment=testbed_pointmaze_medium
  - +arm=ssrs_target_0.02
  env_steps: 0
  code: 860d2a6
