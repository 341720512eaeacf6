- time: '2026-12-15T01:08:56'
  session: start
  overrides:
  - shaping=ssrs
  - seed=0
  - +experiment=sparse_hero
  env_steps: 0
