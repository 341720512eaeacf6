- time: '2026-12-14T22:05:23'
  session: start
  overrides:
  - +variant=supervised
  - seed=2
  - +experiment=dial_fetch_push
  - progress=False
  env_steps: 0
