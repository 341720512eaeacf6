- time: '2026-12-15T03:05:40'
  session: start
  overrides:
  - shaping=ssrs
  - seed=2
  - +experiment=sparse_venture
  - +variant=target_0.02
  env_steps: 0
