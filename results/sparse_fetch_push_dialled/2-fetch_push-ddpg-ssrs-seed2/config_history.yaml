- time: '2026-12-15T01:09:00'
  session: start
  overrides:
  - shaping=ssrs
  - seed=2
  - +experiment=sparse_fetch_push
  - +variant=target_0.02
  env_steps: 0
