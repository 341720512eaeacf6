- time: '2026-12-22T06:17:02'
  session: start
  overrides:
  - seed=0
  - +experiment=testbed_pointmaze_medium
  - +arm=ssrs_potential
  env_steps: 0
  code: 860d2a6
