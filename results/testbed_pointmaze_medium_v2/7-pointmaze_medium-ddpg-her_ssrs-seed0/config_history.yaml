- time: '2026-12-22T07:11:51'
  session: start
  overrides:
  - seed=0
  - +experiment=testbed_pointmaze_medium
  - +arm=her_ssrs
  env_steps: 0
  code: 860d2a6
- time: '2026-12-22T08:32:07'
  session: auto-resume
  overrides:
  - seed=0
  - +experiment=testbed_pointmaze_medium
  - +arm=her_ssrs
  changed: {}
  env_steps: 220000
  code: 860d2a6
