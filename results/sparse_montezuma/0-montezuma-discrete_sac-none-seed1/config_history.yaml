- time: '2026-12-21T20:46:45'
  session: start
  overrides:
  - seed=1
  - shaping=none
  - +experiment=sparse_montezuma
  env_steps: 0
