- time: '2026-12-21T14:55:13'
  session: start
  overrides:
  - seed=1
  - +game=seaquest
  - +arm=ssrs
  - +experiment=atari_grid
  env_steps: 0
