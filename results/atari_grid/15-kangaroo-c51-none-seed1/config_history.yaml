- time: '2026-12-21T15:24:33'
  session: start
  overrides:
  - seed=1
  - +game=kangaroo
  - +arm=plain
  - +experiment=atari_grid
  env_steps: 0
