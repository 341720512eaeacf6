# SSRS-C: weak view = Gaussian noise, strong view = cutout of floor(log2 d) random features per row.
weak:
  name: gaussian
  sigma: 0.1
strong:
  name: cutout
  n_features: null      # null = floor(log2 d)
