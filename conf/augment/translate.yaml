# Weak view = Gaussian noise, strong view = a random shift of up to 10% of the feature axis.
weak:
  name: gaussian
  sigma: 0.1
strong:
  name: translate
  max_fraction: 0.1
