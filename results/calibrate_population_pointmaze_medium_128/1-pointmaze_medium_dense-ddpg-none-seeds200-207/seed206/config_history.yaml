- time: '2026-12-25T10:37:38'
  session: start
  overrides:
  - +experiment=calibrate_population_pointmaze_medium
  - +arm=oracle
  - algo.hidden_sizes=[128,128]
  population: /work/calib128/multirun/calibrate_population_pointmaze_medium_128/1-pointmaze_medium_dense-ddpg-none-seeds200-207
  env_steps: 0
  code: 1f251d9
- time: '2026-12-25T12:48:27'
  session: resume
  overrides:
  - +experiment=calibrate_population_pointmaze_medium
  - +arm=oracle
  - algo.hidden_sizes=[128,128]
  changed: {}
  population: /work/calib128/multirun/calibrate_population_pointmaze_medium_128/1-pointmaze_medium_dense-ddpg-none-seeds200-207
  env_steps: 180000
  code: 1f251d9
