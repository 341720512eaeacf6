# @package _global_
# Algorithm 1 literally: shaped rewards persisted in the buffer every relabel_every env steps,
# with the authors' adaptive p_u schedule.
shaping:
  mode: buffer
  relabel_every: 1000
  adaptive_p_u: true
