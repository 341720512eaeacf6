- time: '2026-12-15T02:04:37'
  session: start
  overrides:
  - shaping=none
  - seed=0
  - +experiment=sparse_venture
  env_steps: 0
