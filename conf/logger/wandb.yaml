# torchrl WandbLogger (pip install "ssrs_torchrl[wandb]"); options go to wandb.init
backend: wandb
options:
  project: ssrs_torchrl
  mode: offline
