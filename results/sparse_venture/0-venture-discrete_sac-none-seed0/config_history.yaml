- time: '2026-12-15T02:04:37'
  session: start
  overrides:
  - shaping=none
  - seed=0
  - +experiment=sparse_venture
  env_steps: 0
- time: '2026-12-15T03:01:17'
  session: auto-resume
  overrides:
  - shaping=none
  - seed=0
  - +experiment=sparse_venture
  changed: {}
  env_steps: 250000
- time: '2026-12-15T03:42:58'
  session: auto-resume
  overrides:
  - shaping=none
  - seed=0
  - +experiment=sparse_venture
  changed: {}
  env_steps: 250000
