- time: '2026-12-18T03:19:23'
  session: start
  overrides:
  - seed=0
  - +arm=her
  - +experiment=testbed_pointmaze_medium
  env_steps: 0
- time: '2026-12-18T04:09:19'
  session: resume
  overrides:
  - resume=multirun/testbed_pointmaze_medium/4-pointmaze_medium-ddpg-her-seed0
  changed: {}
  env_steps: 100000
- time: '2026-12-18T05:30:53'
  session: auto-resume
  overrides:
  - seed=0
  - +arm=her
  - +experiment=testbed_pointmaze_medium
  changed: {}
  env_steps: 100000
