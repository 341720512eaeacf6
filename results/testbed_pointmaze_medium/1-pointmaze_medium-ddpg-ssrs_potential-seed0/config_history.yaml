- time: '2026-12-18T00:03:37'
  session: start
  overrides:
  - seed=0
  - +arm=ssrs_potential
  - +experiment=testbed_pointmaze_medium
  env_steps: 0
