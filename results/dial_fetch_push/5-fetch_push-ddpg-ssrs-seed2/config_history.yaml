- time: '2026-12-14T21:48:00'
  session: start
  overrides:
  - +variant=weight_0.1
  - seed=2
  - +experiment=dial_fetch_push
  - progress=False
  env_steps: 0
