- time: '2026-12-22T07:57:56'
  session: start
  overrides:
  - seed=1
  - +experiment=testbed_pointmaze_medium
  - +arm=plain
  env_steps: 0
  code: 860d2a6
- time: '2026-12-22T08:32:07'
  session: auto-resume
  overrides:
  - seed=1
  - +experiment=testbed_pointmaze_medium
  - +arm=plain
  changed: {}
  env_steps: 0
  code: 860d2a6
