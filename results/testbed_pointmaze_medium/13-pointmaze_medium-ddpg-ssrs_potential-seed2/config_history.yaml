- time: '2026-12-18T10:19:32'
  session: start
  overrides:
  - seed=2
  - +arm=ssrs_potential
  - +experiment=testbed_pointmaze_medium
  env_steps: 0
- time: '2026-12-18T11:49:00'
  session: auto-resume
  overrides:
  - seed=2
  - +arm=ssrs_potential
  - +experiment=testbed_pointmaze_medium
  changed: {}
  env_steps: 180000
