- time: '2026-12-24T18:13:44'
  session: start
  overrides:
  - seed=7
  - +experiment=testbed_pointmaze_medium
  - +arm=oracle
  env_steps: 0
  code: 860d2a6
