# @package shaping
# The dial turned down: unlabelled rows weigh a tenth in L_r, so more of them look rewarded
base_weight: 0.1
