- time: '2026-12-22T10:01:20'
  session: start
  overrides:
  - seed=1
  - +experiment=testbed_pointmaze_medium
  - +arm=supervised
  env_steps: 0
  code: 860d2a6
- time: '2026-12-22T11:39:03'
  session: auto-resume
  overrides:
  - seed=1
  - +experiment=testbed_pointmaze_medium
  - +arm=supervised
  changed: {}
  env_steps: 200000
  code: 860d2a6
