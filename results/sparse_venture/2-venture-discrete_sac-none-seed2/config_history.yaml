- time: '2026-12-15T03:46:27'
  session: start
  overrides:
  - shaping=none
  - seed=2
  - +experiment=sparse_venture
  env_steps: 0
