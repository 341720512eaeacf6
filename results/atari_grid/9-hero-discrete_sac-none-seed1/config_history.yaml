- time: '2026-12-21T13:18:08'
  session: start
  overrides:
  - seed=1
  - +game=hero
  - +arm=plain
  - +experiment=atari_grid
  env_steps: 0
