- time: '2026-12-21T17:53:40'
  session: start
  overrides:
  - seed=2
  - +game=hero
  - +arm=ssrs_target_0.02
  - +experiment=atari_grid
  env_steps: 0
