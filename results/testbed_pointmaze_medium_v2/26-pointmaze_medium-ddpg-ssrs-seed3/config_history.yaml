- time: '2026-12-24T01:37:56'
  session: start
  overrides:
  - seed=3
  - +experiment=testbed_pointmaze_medium
  - +arm=ssrs
  env_steps: 0
  code: 860d2a6
