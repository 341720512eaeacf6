- time: '2026-12-17T21:41:30'
  session: start
  overrides:
  - seed=1
  - env=pointmaze_medium_dense
  - +experiment=calibrate_pointmaze_medium
  env_steps: 0
