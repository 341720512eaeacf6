- time: '2026-12-24T09:13:31'
  session: start
  overrides:
  - seed=4
  - +experiment=testbed_pointmaze_medium
  - +arm=ssrs
  env_steps: 0
  code: 860d2a6
- time: '2026-12-24T10:10:55'
  session: auto-resume
  overrides:
  - seed=4
  - +experiment=testbed_pointmaze_medium
  - +arm=ssrs
  changed: {}
  env_steps: 205250
  code: 860d2a6
