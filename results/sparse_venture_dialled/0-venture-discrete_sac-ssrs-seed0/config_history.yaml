- time: '2026-12-15T01:29:56'
  session: start
  overrides:
  - shaping=ssrs
  - seed=0
  - +experiment=sparse_venture
  - +variant=target_0.02
  env_steps: 0
