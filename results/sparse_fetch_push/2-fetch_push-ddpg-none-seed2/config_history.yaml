- time: '2026-12-14T22:51:27'
  session: start
  overrides:
  - shaping=none
  - seed=2
  - +experiment=sparse_fetch_push
  env_steps: 0
- time: '2026-12-15T00:10:48'
  session: auto-resume
  overrides:
  - shaping=none
  - seed=2
  - +experiment=sparse_fetch_push
  changed: {}
  env_steps: 100000
