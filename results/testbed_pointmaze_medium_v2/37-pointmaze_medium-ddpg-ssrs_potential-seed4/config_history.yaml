- time: '2026-12-24T11:25:14'
  session: start
  overrides:
  - seed=4
  - +experiment=testbed_pointmaze_medium
  - +arm=ssrs_potential
  env_steps: 0
  code: 860d2a6
