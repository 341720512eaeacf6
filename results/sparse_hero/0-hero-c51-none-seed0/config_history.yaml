- time: '2026-12-15T00:10:37'
  session: start
  overrides:
  - shaping=none
  - seed=0
  - +experiment=sparse_hero
  env_steps: 0
