- time: '2026-12-18T18:18:09'
  session: start
  overrides:
  - seed=0
  - +game=hero
  - +arm=ssrs_target_0.02
  - +experiment=atari_grid
  env_steps: 0
