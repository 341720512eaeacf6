- time: '2026-12-24T12:22:29'
  session: start
  overrides:
  - seed=4
  - +experiment=testbed_pointmaze_medium
  - +arm=her
  env_steps: 0
  code: 860d2a6
- time: '2026-12-24T13:27:51'
  session: auto-resume
  overrides:
  - seed=4
  - +experiment=testbed_pointmaze_medium
  - +arm=her
  changed: {}
  env_steps: 234600
  code: 860d2a6
