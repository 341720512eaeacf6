- time: '2026-12-23T23:34:48'
  session: start
  overrides:
  - seed=3
  - +experiment=testbed_pointmaze_medium
  - +arm=plain
  env_steps: 0
  code: 860d2a6
- time: '2026-12-24T00:08:44'
  session: auto-resume
  overrides:
  - seed=3
  - +experiment=testbed_pointmaze_medium
  - +arm=plain
  changed: {}
  env_steps: 20000
  code: 860d2a6
- time: '2026-12-24T00:18:57'
  session: auto-resume
  overrides:
  - seed=3
  - +experiment=testbed_pointmaze_medium
  - +arm=plain
  changed: {}
  env_steps: 105450
  code: 860d2a6
