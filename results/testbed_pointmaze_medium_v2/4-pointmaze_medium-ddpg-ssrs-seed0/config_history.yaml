- time: '2026-12-22T06:00:26'
  session: start
  overrides:
  - seed=0
  - +experiment=testbed_pointmaze_medium
  - +arm=supervised
  env_steps: 0
  code: 860d2a6
