- time: '2026-12-15T00:24:56'
  session: start
  overrides:
  - shaping=ssrs
  - seed=0
  - +experiment=sparse_fetch_push
  - +variant=target_0.02
  env_steps: 0
