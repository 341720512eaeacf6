- time: '2026-12-24T18:08:40'
  session: start
  overrides:
  - seed=7
  - +experiment=testbed_pointmaze_medium
  - +arm=plain
  env_steps: 0
  code: 860d2a6
