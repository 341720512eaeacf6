- time: '2026-12-24T19:06:50'
  session: start
  overrides:
  - seed=7
  - +experiment=testbed_pointmaze_medium
  - +arm=ssrs_target_0.02
  env_steps: 0
  code: 860d2a6
- time: '2026-12-24T20:15:28'
  session: auto-resume
  overrides:
  - seed=7
  - +experiment=testbed_pointmaze_medium
  - +arm=ssrs_target_0.02
  changed: {}
  env_steps: 211700
  code: 860d2a6
