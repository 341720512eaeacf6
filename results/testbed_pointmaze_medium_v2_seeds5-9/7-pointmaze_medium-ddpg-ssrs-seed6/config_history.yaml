- time: '2026-12-24T16:13:10'
  session: start
  overrides:
  - seed=6
  - +experiment=testbed_pointmaze_medium
  - +arm=ssrs
  env_steps: 0
  code: 860d2a6
- time: '2026-12-24T16:52:43'
  session: auto-resume
  overrides:
  - seed=6
  - +experiment=testbed_pointmaze_medium
  - +arm=ssrs
  changed: {}
  env_steps: 36850
  code: 860d2a6
