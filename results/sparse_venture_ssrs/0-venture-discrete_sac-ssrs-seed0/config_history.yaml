- time: '2026-12-15T03:57:28'
  session: start
  overrides:
  - shaping=ssrs
  - seed=0
  - +experiment=sparse_venture
  env_steps: 0
