- time: '2026-12-17T21:41:29'
  session: start
  overrides:
  - seed=1
  - env=pointmaze_medium
  - +experiment=calibrate_pointmaze_medium
  env_steps: 0
