- time: '2026-12-24T05:28:06'
  session: start
  overrides:
  - seed=0
  - +game=hero
  - +arm=sors
  - +experiment=atari_hero_baselines
  env_steps: 0
  code: e27405f
- time: '2026-12-24T06:48:55'
  session: auto-resume
  overrides:
  - seed=0
  - +game=hero
  - +arm=sors
  - +experiment=atari_hero_baselines
  changed: {}
  env_steps: 175000
  code: e27405f
