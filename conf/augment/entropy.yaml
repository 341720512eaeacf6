# SSRS-S: weak view = Gaussian noise, strong view = the paper's entropy augmentation.
weak:
  name: gaussian
  sigma: 0.1            # fraction of each feature's batch std
strong:
  name: entropy
  n_chunks: 16          # the paper's n
