- time: '2026-12-14T22:51:27'
  session: start
  overrides:
  - shaping=none
  - seed=2
  - +experiment=sparse_fetch_push
  env_steps: 0
