- time: '2026-12-14T21:55:14'
  session: start
  overrides:
  - +variant=target_0.02
  - seed=1
  - +experiment=dial_fetch_push
  - progress=False
  env_steps: 0
