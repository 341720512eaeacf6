- time: '2026-12-15T01:46:47'
  session: start
  overrides:
  - shaping=ssrs
  - seed=2
  - +experiment=sparse_hero
  env_steps: 0
