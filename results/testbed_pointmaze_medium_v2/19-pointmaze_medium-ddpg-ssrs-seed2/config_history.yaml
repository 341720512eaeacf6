- time: '2026-12-23T20:52:54'
  session: start
  overrides:
  - seed=2
  - +experiment=testbed_pointmaze_medium
  - +arm=ssrs_target_0.02
  env_steps: 0
  code: 860d2a6
