- time: '2026-12-14T23:12:11'
  session: start
  overrides:
  - shaping=her
  - seed=2
  - +experiment=sparse_fetch_push
  env_steps: 0
