- time: '2026-12-15T04:40:07'
  session: start
  overrides:
  - shaping=ssrs
  - seed=1
  - +experiment=sparse_venture
  env_steps: 0
