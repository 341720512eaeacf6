- time: '2026-12-23T22:49:01'
  session: start
  overrides:
  - seed=2
  - +experiment=testbed_pointmaze_medium
  - +arm=her
  env_steps: 0
  code: 860d2a6
