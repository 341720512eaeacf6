- time: '2026-12-22T12:44:20'
  session: start
  overrides:
  - seed=2
  - +experiment=testbed_pointmaze_medium
  - +arm=plain
  env_steps: 0
  code: 860d2a6
