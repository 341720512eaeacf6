- time: '2026-12-15T07:49:22'
  session: start
  overrides:
  - shaping=ssrs
  - seed=0
  - +experiment=sparse_montezuma
  env_steps: 0
