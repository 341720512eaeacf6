- time: '2026-12-18T01:13:52'
  session: start
  overrides:
  - seed=0
  - +arm=sors
  - +experiment=testbed_pointmaze_medium
  env_steps: 0
- time: '2026-12-18T02:13:55'
  session: auto-resume
  overrides:
  - seed=0
  - +arm=sors
  - +experiment=testbed_pointmaze_medium
  changed: {}
  env_steps: 80000
- time: '2026-12-18T02:51:58'
  session: auto-resume
  overrides:
  - seed=0
  - +arm=sors
  - +experiment=testbed_pointmaze_medium
  changed: {}
  env_steps: 180000
