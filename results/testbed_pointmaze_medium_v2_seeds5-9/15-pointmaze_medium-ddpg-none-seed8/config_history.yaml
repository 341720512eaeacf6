- time: '2026-12-24T20:34:43'
  session: start
  overrides:
  - seed=8
  - +experiment=testbed_pointmaze_medium
  - +arm=plain
  env_steps: 0
  code: 860d2a6
