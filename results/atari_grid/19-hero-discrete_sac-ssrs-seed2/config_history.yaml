- time: '2026-12-21T17:28:30'
  session: start
  overrides:
  - seed=2
  - +game=hero
  - +arm=ssrs
  - +experiment=atari_grid
  env_steps: 0
