- time: '2026-12-23T22:52:09'
  session: start
  overrides:
  - seed=2
  - +experiment=testbed_pointmaze_medium
  - +arm=her_ssrs
  env_steps: 0
  code: 860d2a6
- time: '2026-12-24T00:08:44'
  session: auto-resume
  overrides:
  - seed=2
  - +experiment=testbed_pointmaze_medium
  - +arm=her_ssrs
  changed: {}
  env_steps: 260000
  code: 860d2a6
