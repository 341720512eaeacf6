- time: '2026-12-14T23:08:43'
  session: start
  overrides:
  - shaping=her
  - seed=1
  - +experiment=sparse_fetch_push
  env_steps: 0
