- time: '2026-12-17T20:22:21'
  session: start
  overrides:
  - seed=0
  - env=pointmaze_umaze_dense
  - +experiment=calibrate_pointmaze
  env_steps: 0
