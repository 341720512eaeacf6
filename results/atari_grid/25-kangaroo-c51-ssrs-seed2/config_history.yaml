- time: '2026-12-21T19:25:30'
  session: start
  overrides:
  - seed=2
  - +game=kangaroo
  - +arm=ssrs
  - +experiment=atari_grid
  env_steps: 0
- time: '2026-12-21T19:56:40'
  session: auto-resume
  overrides:
  - seed=2
  - +game=kangaroo
  - +arm=ssrs
  - +experiment=atari_grid
  changed: {}
  env_steps: 0
