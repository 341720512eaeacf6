- time: '2026-12-22T10:23:16'
  session: start
  overrides:
  - seed=1
  - +experiment=testbed_pointmaze_medium
  - +arm=ssrs_potential
  env_steps: 0
  code: 860d2a6
- time: '2026-12-22T11:39:03'
  session: auto-resume
  overrides:
  - seed=1
  - +experiment=testbed_pointmaze_medium
  - +arm=ssrs_potential
  changed: {}
  env_steps: 140000
  code: 860d2a6
