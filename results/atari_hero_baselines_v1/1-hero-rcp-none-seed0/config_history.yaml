- time: '2026-12-24T07:19:44'
  session: start
  overrides:
  - seed=0
  - +game=hero
  - +arm=rcp
  - +experiment=atari_hero_baselines
  env_steps: 0
  code: e27405f
