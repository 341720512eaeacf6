# @package shaping
# The supervised estimator SSRS is measured against: the same network, L_r only (β = 0, no L_QV)
beta: 0.0
monotonicity: false
