- time: '2026-12-21T18:43:07'
  session: start
  overrides:
  - seed=2
  - +game=seaquest
  - +arm=ssrs_target_0.02
  - +experiment=atari_grid
  env_steps: 0
