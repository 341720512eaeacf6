- time: '2026-12-14T21:42:27'
  session: start
  overrides:
  - +variant=balanced
  - seed=2
  - +experiment=dial_fetch_push
  - progress=False
  env_steps: 0
