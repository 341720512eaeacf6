- time: '2026-12-25T09:35:06'
  session: start
  overrides:
  - +experiment=calibrate_population_pointmaze_medium
  - +arm=plain
  population: /work/calib/multirun/calibrate_population_pointmaze_medium/0-pointmaze_medium-ddpg-none-seeds200-207
  env_steps: 0
  code: a9fd4c2
