- time: '2026-12-24T06:08:02'
  session: start
  overrides:
  - seed=3
  - +experiment=testbed_pointmaze_medium
  - +arm=her_ssrs
  env_steps: 0
  code: 860d2a6
- time: '2026-12-24T06:49:13'
  session: auto-resume
  overrides:
  - seed=3
  - +experiment=testbed_pointmaze_medium
  - +arm=her_ssrs
  changed: {}
  env_steps: 20000
  code: 860d2a6
