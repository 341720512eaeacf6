- time: '2026-12-14T21:55:10'
  session: start
  overrides:
  - +variant=target_0.02
  - seed=0
  - +experiment=dial_fetch_push
  - progress=False
  env_steps: 0
