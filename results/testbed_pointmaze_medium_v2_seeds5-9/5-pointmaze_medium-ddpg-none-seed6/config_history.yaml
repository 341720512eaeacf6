- time: '2026-12-24T15:32:58'
  session: start
  overrides:
  - seed=6
  - +experiment=testbed_pointmaze_medium
  - +arm=plain
  env_steps: 0
  code: 860d2a6
