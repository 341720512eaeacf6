- time: '2026-12-14T22:01:05'
  session: start
  overrides:
  - +variant=supervised
  - seed=0
  - +experiment=dial_fetch_push
  - progress=False
  env_steps: 0
