# SSRS-S with the authors' later entropy variant: 256-bin histogram per chunk, entropy in bits.
weak:
  name: gaussian
  sigma: 0.1
strong:
  name: entropy
  n_chunks: 16
  mode: histogram
  bins: 256
