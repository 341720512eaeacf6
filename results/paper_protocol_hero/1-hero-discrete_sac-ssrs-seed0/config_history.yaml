- time: '2026-12-24T02:28:16'
  session: start
  overrides:
  - seed=0
  - +arm=ssrs
  - +experiment=paper_protocol_hero
  env_steps: 0
  code: e27405f
- time: '2026-12-24T03:25:08'
  session: auto-resume
  overrides:
  - seed=0
  - +arm=ssrs
  - +experiment=paper_protocol_hero
  changed: {}
  env_steps: 250000
  code: e27405f
