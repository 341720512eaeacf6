- time: '2026-12-24T10:54:21'
  session: start
  overrides:
  - seed=2
  - +game=hero
  - +arm=rcp
  - +experiment=atari_hero_baselines
  env_steps: 0
  code: e27405f
