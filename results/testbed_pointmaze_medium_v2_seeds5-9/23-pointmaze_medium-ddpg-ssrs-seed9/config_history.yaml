- time: '2026-12-25T00:23:20'
  session: start
  overrides:
  - seed=9
  - +experiment=testbed_pointmaze_medium
  - +arm=ssrs_target_0.02
  env_steps: 0
  code: 860d2a6
