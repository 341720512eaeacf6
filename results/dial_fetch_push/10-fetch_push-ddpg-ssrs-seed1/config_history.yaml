- time: '2026-12-14T22:05:09'
  session: start
  overrides:
  - +variant=supervised
  - seed=1
  - +experiment=dial_fetch_push
  - progress=False
  env_steps: 0
