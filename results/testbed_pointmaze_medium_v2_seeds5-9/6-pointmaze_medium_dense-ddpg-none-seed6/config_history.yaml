- time: '2026-12-24T16:08:27'
  session: start
  overrides:
  - seed=6
  - +experiment=testbed_pointmaze_medium
  - +arm=oracle
  env_steps: 0
  code: 860d2a6
- time: '2026-12-24T16:52:43'
  session: auto-resume
  overrides:
  - seed=6
  - +experiment=testbed_pointmaze_medium
  - +arm=oracle
  changed: {}
  env_steps: 77050
  code: 860d2a6
