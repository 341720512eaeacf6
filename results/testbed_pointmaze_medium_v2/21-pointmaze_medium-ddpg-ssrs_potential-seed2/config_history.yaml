- time: '2026-12-23T22:08:19'
  session: start
  overrides:
  - seed=2
  - +experiment=testbed_pointmaze_medium
  - +arm=ssrs_potential
  env_steps: 0
  code: 860d2a6
