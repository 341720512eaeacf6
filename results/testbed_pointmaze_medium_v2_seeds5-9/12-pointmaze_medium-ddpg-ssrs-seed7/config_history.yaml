- time: '2026-12-24T19:00:47'
  session: start
  overrides:
  - seed=7
  - +experiment=testbed_pointmaze_medium
  - +arm=ssrs
  env_steps: 0
  code: 860d2a6
- time: '2026-12-24T20:15:28'
  session: auto-resume
  overrides:
  - seed=7
  - +experiment=testbed_pointmaze_medium
  - +arm=ssrs
  changed: {}
  env_steps: 282650
  code: 860d2a6
