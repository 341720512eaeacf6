- time: '2026-12-18T01:13:04'
  session: start
  overrides:
  - seed=0
  - +arm=ssrs_target_0.02
  - +experiment=testbed_pointmaze_medium
  env_steps: 0
- time: '2026-12-18T02:13:55'
  session: auto-resume
  overrides:
  - seed=0
  - +arm=ssrs_target_0.02
  - +experiment=testbed_pointmaze_medium
  changed: {}
  env_steps: 100000
- time: '2026-12-18T02:51:58'
  session: auto-resume
  overrides:
  - seed=0
  - +arm=ssrs_target_0.02
  - +experiment=testbed_pointmaze_medium
  changed: {}
  env_steps: 247650
