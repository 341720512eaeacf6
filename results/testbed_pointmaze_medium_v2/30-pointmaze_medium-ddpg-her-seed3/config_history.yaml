- time: '2026-12-24T05:09:51'
  session: start
  overrides:
  - seed=3
  - +experiment=testbed_pointmaze_medium
  - +arm=her
  env_steps: 0
  code: 860d2a6
