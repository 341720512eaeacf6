- time: '2026-12-18T04:57:19'
  session: start
  overrides:
  - seed=1
  - +arm=ssrs_potential
  - +experiment=testbed_pointmaze_medium
  env_steps: 0
- time: '2026-12-18T05:30:54'
  session: auto-resume
  overrides:
  - seed=1
  - +arm=ssrs_potential
  - +experiment=testbed_pointmaze_medium
  changed: {}
  env_steps: 20000
