- time: '2026-12-15T01:29:56'
  session: start
  overrides:
  - shaping=ssrs
  - seed=0
  - +experiment=sparse_venture
  - +variant=target_0.02
  env_steps: 0
- time: '2026-12-15T03:01:17'
  session: auto-resume
  overrides:
  - shaping=ssrs
  - seed=0
  - +experiment=sparse_venture
  - +variant=target_0.02
  changed: {}
  env_steps: 250000
