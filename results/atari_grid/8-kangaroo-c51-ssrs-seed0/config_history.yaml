- time: '2026-12-21T13:18:07'
  session: start
  overrides:
  - seed=0
  - +game=kangaroo
  - +arm=ssrs_target_0.02
  - +experiment=atari_grid
  env_steps: 0
