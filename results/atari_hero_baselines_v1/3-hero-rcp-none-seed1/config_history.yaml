- time: '2026-12-24T09:00:56'
  session: start
  overrides:
  - seed=1
  - +game=hero
  - +arm=rcp
  - +experiment=atari_hero_baselines
  env_steps: 0
  code: e27405f
