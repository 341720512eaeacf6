- time: '2026-12-15T00:47:38'
  session: start
  overrides:
  - shaping=ssrs
  - seed=1
  - +experiment=sparse_fetch_push
  - +variant=target_0.02
  env_steps: 0
