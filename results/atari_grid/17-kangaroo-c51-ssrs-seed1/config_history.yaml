- time: '2026-12-21T15:52:03'
  session: start
  overrides:
  - seed=1
  - +game=kangaroo
  - +arm=ssrs_target_0.02
  - +experiment=atari_grid
  env_steps: 0
- time: '2026-12-21T16:38:00'
  session: auto-resume
  overrides:
  - seed=1
  - +game=kangaroo
  - +arm=ssrs_target_0.02
  - +experiment=atari_grid
  changed: {}
  env_steps: 25000
