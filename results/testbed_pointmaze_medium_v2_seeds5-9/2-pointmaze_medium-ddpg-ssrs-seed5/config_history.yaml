- time: '2026-12-24T14:31:35'
  session: start
  overrides:
  - seed=5
  - +experiment=testbed_pointmaze_medium
  - +arm=ssrs
  env_steps: 0
  code: 860d2a6
