- time: '2026-12-24T11:09:08'
  session: start
  overrides:
  - seed=4
  - +experiment=testbed_pointmaze_medium
  - +arm=supervised
  env_steps: 0
  code: 860d2a6
- time: '2026-12-24T11:25:13'
  session: auto-resume
  overrides:
  - seed=4
  - +experiment=testbed_pointmaze_medium
  - +arm=supervised
  changed: {}
  env_steps: 61950
  code: 860d2a6
