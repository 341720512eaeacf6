- time: '2026-12-21T14:00:47'
  session: start
  overrides:
  - seed=1
  - +game=hero
  - +arm=ssrs
  - +experiment=atari_grid
  env_steps: 0
