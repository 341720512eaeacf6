- time: '2026-12-14T23:29:03'
  session: start
  overrides:
  - shaping=ssrs
  - seed=0
  - +experiment=sparse_fetch_push
  env_steps: 0
- time: '2026-12-15T00:11:05'
  session: auto-resume
  overrides:
  - shaping=ssrs
  - seed=0
  - +experiment=sparse_fetch_push
  changed: {}
  env_steps: 100000
