- time: '2026-12-25T01:10:17'
  session: start
  overrides:
  - seed=9
  - +experiment=testbed_pointmaze_medium
  - +arm=supervised
  env_steps: 0
  code: 860d2a6
