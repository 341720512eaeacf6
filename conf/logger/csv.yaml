# torchrl CSVLogger: <run dir>/metrics/scalars/<metric>.csv (rows: env_steps,value)
backend: csv
