- time: '2026-12-22T11:52:44'
  session: start
  overrides:
  - seed=1
  - +experiment=testbed_pointmaze_medium
  - +arm=her
  env_steps: 0
  code: 860d2a6
