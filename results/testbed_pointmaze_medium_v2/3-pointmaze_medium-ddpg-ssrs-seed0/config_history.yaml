- time: '2026-12-22T04:30:10'
  session: start
  overrides:
  - seed=0
  - +experiment=testbed_pointmaze_medium
  - +arm=ssrs_target_0.02
  env_steps: 0
  code: 860d2a6
- time: '2026-12-22T05:07:45'
  session: auto-resume
  overrides:
  - seed=0
  - +experiment=testbed_pointmaze_medium
  - +arm=ssrs_target_0.02
  changed: {}
  env_steps: 0
  code: 860d2a6
