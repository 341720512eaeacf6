- time: '2026-12-21T15:14:24'
  session: start
  overrides:
  - seed=1
  - +game=seaquest
  - +arm=ssrs_target_0.02
  - +experiment=atari_grid
  env_steps: 0
