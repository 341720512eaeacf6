- time: '2026-12-18T04:58:39'
  session: start
  overrides:
  - seed=1
  - +arm=ssrs_target_0.02
  - +experiment=testbed_pointmaze_medium
  env_steps: 0
- time: '2026-12-18T06:50:45'
  session: auto-resume
  overrides:
  - seed=1
  - +arm=ssrs_target_0.02
  - +experiment=testbed_pointmaze_medium
  changed: {}
  env_steps: 20000
