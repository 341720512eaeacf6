- time: '2026-12-18T03:50:31'
  session: start
  overrides:
  - seed=0
  - +arm=supervised
  - +experiment=testbed_pointmaze_medium
  env_steps: 0
