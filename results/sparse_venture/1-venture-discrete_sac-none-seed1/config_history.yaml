- time: '2026-12-15T02:43:35'
  session: start
  overrides:
  - shaping=none
  - seed=1
  - +experiment=sparse_venture
  env_steps: 0
- time: '2026-12-15T03:01:20'
  session: auto-resume
  overrides:
  - shaping=none
  - seed=1
  - +experiment=sparse_venture
  changed: {}
  env_steps: 25000
- time: '2026-12-15T03:43:04'
  session: auto-resume
  overrides:
  - shaping=none
  - seed=1
  - +experiment=sparse_venture
  changed: {}
  env_steps: 237200
