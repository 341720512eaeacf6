- time: '2026-12-18T19:35:42'
  session: start
  overrides:
  - seed=0
  - +game=kangaroo
  - +arm=plain
  - +experiment=atari_grid
  env_steps: 0
