- time: '2026-12-14T23:12:11'
  session: start
  overrides:
  - shaping=her
  - seed=2
  - +experiment=sparse_fetch_push
  env_steps: 0
- time: '2026-12-15T00:11:01'
  session: auto-resume
  overrides:
  - shaping=her
  - seed=2
  - +experiment=sparse_fetch_push
  changed: {}
  env_steps: 100000
