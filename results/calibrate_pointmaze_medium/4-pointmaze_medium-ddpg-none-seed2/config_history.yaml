- time: '2026-12-17T22:42:08'
  session: start
  overrides:
  - seed=2
  - env=pointmaze_medium
  - +experiment=calibrate_pointmaze_medium
  env_steps: 0
- time: '2026-12-17T23:11:27'
  session: auto-resume
  overrides:
  - seed=2
  - env=pointmaze_medium
  - +experiment=calibrate_pointmaze_medium
  changed: {}
  env_steps: 40000
