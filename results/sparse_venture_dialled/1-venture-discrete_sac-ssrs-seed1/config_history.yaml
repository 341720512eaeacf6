- time: '2026-12-15T02:11:08'
  session: start
  overrides:
  - shaping=ssrs
  - seed=1
  - +experiment=sparse_venture
  - +variant=target_0.02
  env_steps: 0
- time: '2026-12-15T03:01:20'
  session: auto-resume
  overrides:
  - shaping=ssrs
  - seed=1
  - +experiment=sparse_venture
  - +variant=target_0.02
  changed: {}
  env_steps: 225000
