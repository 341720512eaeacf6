- time: '2026-12-15T01:29:22'
  session: start
  overrides:
  - shaping=ssrs
  - seed=1
  - +experiment=sparse_hero
  env_steps: 0
