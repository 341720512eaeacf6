- time: '2026-12-21T17:16:18'
  session: start
  overrides:
  - seed=2
  - +game=hero
  - +arm=plain
  - +experiment=atari_grid
  env_steps: 0
