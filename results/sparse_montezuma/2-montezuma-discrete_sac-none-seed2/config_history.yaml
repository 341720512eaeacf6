- time: '2026-12-21T21:26:13'
  session: start
  overrides:
  - seed=2
  - shaping=none
  - +experiment=sparse_montezuma
  env_steps: 0
