- time: '2026-12-24T21:15:56'
  session: start
  overrides:
  - seed=8
  - +experiment=testbed_pointmaze_medium
  - +arm=oracle
  env_steps: 0
  code: 860d2a6
