- time: '2026-12-14T22:51:57'
  session: start
  overrides:
  - shaping=her
  - seed=0
  - +experiment=sparse_fetch_push
  env_steps: 0
- time: '2026-12-15T00:10:53'
  session: auto-resume
  overrides:
  - shaping=her
  - seed=0
  - +experiment=sparse_fetch_push
  changed: {}
  env_steps: 100000
