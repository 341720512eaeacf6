- time: '2026-12-21T18:07:31'
  session: start
  overrides:
  - seed=2
  - +game=seaquest
  - +arm=plain
  - +experiment=atari_grid
  env_steps: 0
