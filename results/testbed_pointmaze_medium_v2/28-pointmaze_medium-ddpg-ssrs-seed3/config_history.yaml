- time: '2026-12-24T02:54:28'
  session: start
  overrides:
  - seed=3
  - +experiment=testbed_pointmaze_medium
  - +arm=supervised
  env_steps: 0
  code: 860d2a6
- time: '2026-12-24T03:25:21'
  session: auto-resume
  overrides:
  - seed=3
  - +experiment=testbed_pointmaze_medium
  - +arm=supervised
  changed: {}
  env_steps: 0
  code: 860d2a6
