- time: '2026-12-21T20:14:21'
  session: start
  overrides:
  - seed=2
  - +game=kangaroo
  - +arm=ssrs_target_0.02
  - +experiment=atari_grid
  env_steps: 0
