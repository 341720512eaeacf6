# Networks: how every MLP of the run is built (backbone, SSRS estimator, SORS ensemble, RCP).
# Their sizes stay with their owners (algo.hidden_sizes, shaping.hidden). E.g. model.activation=tanh
name: mlp
_registry_:  # builder and schema of this network kind (ssrs_torchrl/registry.py, ssrs_torchrl/models.py)
  builder: ssrs_torchrl.models:make_mlp
  schema: ssrs_torchrl.schema:MLP
activation: relu        # relu | tanh | elu | gelu | silu
layer_norm: false       # a LayerNorm after each hidden layer (before its activation)
