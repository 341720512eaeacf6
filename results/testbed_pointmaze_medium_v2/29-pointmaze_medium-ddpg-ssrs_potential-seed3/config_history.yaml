- time: '2026-12-24T04:08:08'
  session: start
  overrides:
  - seed=3
  - +experiment=testbed_pointmaze_medium
  - +arm=ssrs_potential
  env_steps: 0
  code: 860d2a6
