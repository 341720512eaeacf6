- time: '2026-12-18T18:53:31'
  session: start
  overrides:
  - seed=0
  - +game=seaquest
  - +arm=ssrs
  - +experiment=atari_grid
  env_steps: 0
