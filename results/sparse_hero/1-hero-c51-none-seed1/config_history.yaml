- time: '2026-12-15T00:26:57'
  session: start
  overrides:
  - shaping=none
  - seed=1
  - +experiment=sparse_hero
  env_steps: 0
