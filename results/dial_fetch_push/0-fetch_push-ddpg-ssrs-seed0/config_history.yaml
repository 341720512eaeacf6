- time: '2026-12-14T21:31:54'
  session: start
  overrides:
  - +variant=balanced
  - seed=0
  - +experiment=dial_fetch_push
  - progress=False
  env_steps: 0
