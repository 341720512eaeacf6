# SSRS-M: weak view = Gaussian noise, strong view = moving-average smoothing over the feature axis.
weak:
  name: gaussian
  sigma: 0.1
strong:
  name: smooth
  window: 3
