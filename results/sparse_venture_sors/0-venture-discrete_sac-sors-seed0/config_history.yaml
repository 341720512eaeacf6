- time: '2026-12-15T05:11:32'
  session: start
  overrides:
  - shaping=sors
  - seed=0
  - +experiment=sparse_venture
  env_steps: 0
- time: '2026-12-15T05:35:32'
  session: auto-resume
  overrides:
  - shaping=sors
  - seed=0
  - +experiment=sparse_venture
  changed: {}
  env_steps: 50000
