- time: '2026-12-18T12:21:44'
  session: start
  overrides:
  - seed=2
  - +arm=ssrs_target_0.02
  - +experiment=testbed_pointmaze_medium
  env_steps: 0
