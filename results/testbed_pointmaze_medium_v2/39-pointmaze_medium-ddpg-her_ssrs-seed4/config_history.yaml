- time: '2026-12-24T12:33:28'
  session: start
  overrides:
  - seed=4
  - +experiment=testbed_pointmaze_medium
  - +arm=her_ssrs
  env_steps: 0
  code: 860d2a6
- time: '2026-12-24T13:27:52'
  session: auto-resume
  overrides:
  - seed=4
  - +experiment=testbed_pointmaze_medium
  - +arm=her_ssrs
  changed: {}
  env_steps: 153100
  code: 860d2a6
