- time: '2026-12-24T07:54:37'
  session: start
  overrides:
  - seed=4
  - +experiment=testbed_pointmaze_medium
  - +arm=plain
  env_steps: 0
  code: 860d2a6
