- time: '2026-12-15T04:27:28'
  session: start
  overrides:
  - shaping=ssrs
  - seed=2
  - +experiment=sparse_venture
  env_steps: 0
