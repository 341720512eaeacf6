- time: '2026-12-24T17:28:12'
  session: start
  overrides:
  - seed=6
  - +experiment=testbed_pointmaze_medium
  - +arm=supervised
  env_steps: 0
  code: 860d2a6
