- time: '2026-12-18T08:41:17'
  session: start
  overrides:
  - seed=0
  - env=fetch_push_dense
  - +experiment=calibrate_fetch_push
  env_steps: 0
- time: '2026-12-18T09:23:28'
  session: auto-resume
  overrides:
  - env=fetch_push_dense
  - seed=0
  - algo=ddpg
  - +experiment=calibrate_fetch_push
  changed: {}
  env_steps: 226100
