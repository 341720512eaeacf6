# Both views Gaussian: weak small noise, strong large noise (a baseline for the augmentation ablation).
weak:
  name: gaussian
  sigma: 0.1
strong:
  name: gaussian
  sigma: 0.5
