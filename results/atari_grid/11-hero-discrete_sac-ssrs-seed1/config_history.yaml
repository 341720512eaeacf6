- time: '2026-12-21T14:17:41'
  session: start
  overrides:
  - seed=1
  - +game=hero
  - +arm=ssrs_target_0.02
  - +experiment=atari_grid
  env_steps: 0
