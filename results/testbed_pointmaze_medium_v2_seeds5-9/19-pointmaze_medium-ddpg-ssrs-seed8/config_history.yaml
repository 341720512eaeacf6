- time: '2026-12-24T22:08:17'
  session: start
  overrides:
  - seed=8
  - +experiment=testbed_pointmaze_medium
  - +arm=supervised
  env_steps: 0
  code: 860d2a6
