- time: '2026-12-22T06:59:51'
  session: start
  overrides:
  - seed=0
  - +experiment=testbed_pointmaze_medium
  - +arm=her
  env_steps: 0
  code: 860d2a6
