- time: '2026-12-15T05:18:32'
  session: start
  overrides:
  - shaping=sors
  - seed=1
  - +experiment=sparse_venture
  env_steps: 0
- time: '2026-12-15T05:35:32'
  session: auto-resume
  overrides:
  - shaping=sors
  - seed=1
  - +experiment=sparse_venture
  changed: {}
  env_steps: 25000
- time: '2026-12-15T05:49:55'
  session: auto-resume
  overrides:
  - shaping=sors
  - seed=1
  - +experiment=sparse_venture
  changed: {}
  env_steps: 68200
