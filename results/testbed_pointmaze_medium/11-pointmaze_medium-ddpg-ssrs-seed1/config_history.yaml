- time: '2026-12-18T08:10:08'
  session: start
  overrides:
  - seed=1
  - +arm=supervised
  - +experiment=testbed_pointmaze_medium
  env_steps: 0
- time: '2026-12-18T08:35:38'
  session: auto-resume
  overrides:
  - seed=1
  - +arm=supervised
  - +experiment=testbed_pointmaze_medium
  changed: {}
  env_steps: 20000
