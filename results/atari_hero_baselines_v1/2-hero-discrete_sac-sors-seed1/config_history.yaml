- time: '2026-12-24T07:47:25'
  session: start
  overrides:
  - seed=1
  - +game=hero
  - +arm=sors
  - +experiment=atari_hero_baselines
  env_steps: 0
  code: e27405f
