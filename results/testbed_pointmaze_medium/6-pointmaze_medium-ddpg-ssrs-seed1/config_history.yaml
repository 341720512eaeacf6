- time: '2026-12-18T03:51:57'
  session: start
  overrides:
  - seed=1
  - +arm=ssrs
  - +experiment=testbed_pointmaze_medium
  env_steps: 0
