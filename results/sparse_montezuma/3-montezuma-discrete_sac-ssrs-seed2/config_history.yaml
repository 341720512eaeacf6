- time: '2026-12-21T21:26:48'
  session: start
  overrides:
  - seed=2
  - shaping=ssrs
  - +experiment=sparse_montezuma
  env_steps: 0
