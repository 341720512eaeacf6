- time: '2026-12-21T18:30:15'
  session: start
  overrides:
  - seed=2
  - +game=seaquest
  - +arm=ssrs
  - +experiment=atari_grid
  env_steps: 0
