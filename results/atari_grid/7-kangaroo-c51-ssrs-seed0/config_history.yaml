- time: '2026-12-18T19:38:11'
  session: start
  overrides:
  - seed=0
  - +game=kangaroo
  - +arm=ssrs
  - +experiment=atari_grid
  env_steps: 0
