- time: '2026-12-24T15:25:00'
  session: start
  overrides:
  - seed=5
  - +experiment=testbed_pointmaze_medium
  - +arm=supervised
  env_steps: 0
  code: 860d2a6
