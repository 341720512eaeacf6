# SORS (Memarian et al. 2021): a reward ensemble learned by ranking stored trajectories by their
# sparse return (Bradley-Terry); its mean replaces the env reward for the backbone.
name: sors
_registry_:  # builder, schema and requirements of this method (ssrs_torchrl/registry.py)
  builder: ssrs_torchrl.train.shaping.sors:SORSShaping
  schema: ssrs_torchrl.schema:SORS
ensemble: 4             # reward-model members
hidden: [64, 64]        # MLP widths of each member
lr: 3e-4
trajectories: 200       # complete trajectories kept for ranking
update_every: 1000      # P_r: env steps between reward-model rounds
updates: 50             # N_r: ranking steps per round
pairs: 16               # trajectory pairs per ranking step
ties: half              # equal sparse returns: half (target 1/2) | skip
