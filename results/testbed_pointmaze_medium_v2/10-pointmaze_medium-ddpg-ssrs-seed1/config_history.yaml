- time: '2026-12-22T09:12:35'
  session: start
  overrides:
  - seed=1
  - +experiment=testbed_pointmaze_medium
  - +arm=ssrs
  env_steps: 0
  code: 860d2a6
