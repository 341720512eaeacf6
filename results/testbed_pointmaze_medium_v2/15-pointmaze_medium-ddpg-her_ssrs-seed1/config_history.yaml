- time: '2026-12-22T12:00:35'
  session: start
  overrides:
  - seed=1
  - +experiment=testbed_pointmaze_medium
  - +arm=her_ssrs
  env_steps: 0
  code: 860d2a6
