- time: '2026-12-17T20:44:11'
  session: start
  overrides:
  - seed=0
  - env=pointmaze_medium
  - +experiment=calibrate_pointmaze_medium
  env_steps: 0
