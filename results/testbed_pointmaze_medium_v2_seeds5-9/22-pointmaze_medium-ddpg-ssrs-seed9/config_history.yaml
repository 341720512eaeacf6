- time: '2026-12-25T00:21:48'
  session: start
  overrides:
  - seed=9
  - +experiment=testbed_pointmaze_medium
  - +arm=ssrs
  env_steps: 0
  code: 860d2a6
