- time: '2026-12-18T18:19:00'
  session: start
  overrides:
  - seed=0
  - +game=seaquest
  - +arm=plain
  - +experiment=atari_grid
  env_steps: 0
