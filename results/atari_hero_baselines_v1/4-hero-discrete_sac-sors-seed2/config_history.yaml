- time: '2026-12-24T09:20:22'
  session: start
  overrides:
  - seed=2
  - +game=hero
  - +arm=sors
  - +experiment=atari_hero_baselines
  env_steps: 0
  code: e27405f
- time: '2026-12-24T10:10:40'
  session: auto-resume
  overrides:
  - seed=2
  - +game=hero
  - +arm=sors
  - +experiment=atari_hero_baselines
  changed: {}
  env_steps: 90000
  code: e27405f
