# torchrl TensorboardLogger (pip install "ssrs_torchrl[tensorboard]")
backend: tensorboard
