- time: '2026-12-21T14:44:09'
  session: start
  overrides:
  - seed=1
  - +game=seaquest
  - +arm=plain
  - +experiment=atari_grid
  env_steps: 0
