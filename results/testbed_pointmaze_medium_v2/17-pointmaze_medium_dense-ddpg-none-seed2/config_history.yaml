- time: '2026-12-22T13:00:27'
  session: start
  overrides:
  - seed=2
  - +experiment=testbed_pointmaze_medium
  - +arm=oracle
  env_steps: 0
  code: 860d2a6
