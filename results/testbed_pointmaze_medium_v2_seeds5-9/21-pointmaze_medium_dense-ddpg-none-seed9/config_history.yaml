- time: '2026-12-24T23:52:03'
  session: start
  overrides:
  - seed=9
  - +experiment=testbed_pointmaze_medium
  - +arm=oracle
  env_steps: 0
  code: 860d2a6
