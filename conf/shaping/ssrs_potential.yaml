# Potential-based SSRS (beyond the paper): F = γΦ(s') − Φ(s) added to every sampled reward, Φ(s) the expected
# reward above r0 under the estimator's R_V head, Φ = 0 after `terminated`. Keeps the task's optimal policy
# (Ng, Harada & Russell 1999). The estimator and its training are SSRS's (every key below shaping=ssrs has);
# p_u, λ-decoding, φ* and buffer mode do not apply.
defaults:
  - ssrs
  - _self_
name: ssrs_potential
_registry_:
  builder: ssrs_torchrl.train.shaping.potential:SSRSPotentialShaping
  schema: ssrs_torchrl.schema:SSRS_POTENTIAL
  requires: {sparse_reward: true}
  why: "Φ is the estimator's expected reward above r0"
gamma: ${algo.gamma}    # γ of F: the backbone's discount, so that F telescopes in its returns
potential_scale: 1.0    # Φ multiplier (Φ is in env-reward units: 0..1 on PointMaze and Fetch)
