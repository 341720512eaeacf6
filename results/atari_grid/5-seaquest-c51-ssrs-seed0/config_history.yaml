- time: '2026-12-18T18:54:04'
  session: start
  overrides:
  - seed=0
  - +game=seaquest
  - +arm=ssrs_target_0.02
  - +experiment=atari_grid
  env_steps: 0
