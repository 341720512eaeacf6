- time: '2026-12-15T07:15:09'
  session: start
  overrides:
  - shaping=none
  - seed=0
  - +experiment=sparse_montezuma
  env_steps: 0
