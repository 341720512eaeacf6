- time: '2026-12-24T13:47:06'
  session: start
  overrides:
  - seed=5
  - +experiment=testbed_pointmaze_medium
  - +arm=plain
  env_steps: 0
  code: 860d2a6
