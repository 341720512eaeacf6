- time: '2026-12-18T07:02:27'
  session: start
  overrides:
  - seed=1
  - +arm=sors
  - +experiment=testbed_pointmaze_medium
  env_steps: 0
