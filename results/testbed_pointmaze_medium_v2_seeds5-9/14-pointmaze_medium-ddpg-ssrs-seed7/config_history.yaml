- time: '2026-12-24T20:18:28'
  session: start
  overrides:
  - seed=7
  - +experiment=testbed_pointmaze_medium
  - +arm=supervised
  env_steps: 0
  code: 860d2a6
