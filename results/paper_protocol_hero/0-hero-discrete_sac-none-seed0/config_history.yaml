- time: '2026-12-24T00:18:41'
  session: start
  overrides:
  - seed=0
  - +arm=plain
  - +experiment=paper_protocol_hero
  env_steps: 0
  code: e27405f
