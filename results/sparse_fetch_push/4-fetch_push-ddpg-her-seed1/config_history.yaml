- time: '2026-12-14T23:08:43'
  session: start
  overrides:
  - shaping=her
  - seed=1
  - +experiment=sparse_fetch_push
  env_steps: 0
- time: '2026-12-15T00:10:57'
  session: auto-resume
  overrides:
  - shaping=her
  - seed=1
  - +experiment=sparse_fetch_push
  changed: {}
  env_steps: 100000
