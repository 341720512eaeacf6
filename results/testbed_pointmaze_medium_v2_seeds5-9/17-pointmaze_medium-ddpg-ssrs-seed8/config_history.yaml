- time: '2026-12-24T21:29:03'
  session: start
  overrides:
  - seed=8
  - +experiment=testbed_pointmaze_medium
  - +arm=ssrs
  env_steps: 0
  code: 860d2a6
