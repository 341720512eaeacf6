- time: '2026-12-18T17:42:20'
  session: start
  overrides:
  - seed=0
  - +game=hero
  - +arm=plain
  - +experiment=atari_grid
  env_steps: 0
