- time: '2026-12-14T22:51:57'
  session: start
  overrides:
  - shaping=her
  - seed=0
  - +experiment=sparse_fetch_push
  env_steps: 0
