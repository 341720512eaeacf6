- time: '2026-12-24T00:14:45'
  session: start
  overrides:
  - seed=3
  - +experiment=testbed_pointmaze_medium
  - +arm=oracle
  env_steps: 0
  code: 860d2a6
- time: '2026-12-24T00:57:08'
  session: auto-resume
  overrides:
  - seed=3
  - +experiment=testbed_pointmaze_medium
  - +arm=oracle
  changed: {}
  env_steps: 32050
  code: 860d2a6
