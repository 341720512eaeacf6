- time: '2026-12-21T22:04:00'
  session: start
  overrides:
  - seed=0
  - +game=hero
  - +arm=rcp
  - +experiment=atari_hero_baselines
  env_steps: 0
