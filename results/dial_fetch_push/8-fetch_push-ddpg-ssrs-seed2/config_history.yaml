- time: '2026-12-14T22:01:02'
  session: start
  overrides:
  - +variant=target_0.02
  - seed=2
  - +experiment=dial_fetch_push
  - progress=False
  env_steps: 0
