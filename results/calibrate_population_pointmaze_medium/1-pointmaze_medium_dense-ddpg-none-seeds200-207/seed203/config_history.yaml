- time: '2026-12-25T09:35:06'
  session: start
  overrides:
  - +experiment=calibrate_population_pointmaze_medium
  - +arm=oracle
  population: /work/calib/multirun/calibrate_population_pointmaze_medium/1-pointmaze_medium_dense-ddpg-none-seeds200-207
  env_steps: 0
  code: a9fd4c2
