- time: '2026-12-15T00:48:08'
  session: start
  overrides:
  - shaping=none
  - seed=2
  - +experiment=sparse_hero
  env_steps: 0
