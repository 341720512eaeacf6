- time: '2026-12-18T09:21:11'
  session: start
  overrides:
  - seed=2
  - +arm=ssrs
  - +experiment=testbed_pointmaze_medium
  env_steps: 0
