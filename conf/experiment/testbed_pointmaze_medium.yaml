# @package _global_
# The oracle test bed on PointMaze Medium (DDPG, 300k env steps, 10 evaluation episodes every 10k): every cell at
# one tagged code version and one evaluation protocol (fresh start states at each evaluation, the same ones for
# every arm at one seed), paired by seed. Seeds outermost, so that a partial grid is balanced.
#   python train.py -m hydra/launcher=local hydra.launcher.n_jobs=2 +experiment=testbed_pointmaze_medium \
#     +arm=plain,oracle,ssrs,ssrs_target_0.02,supervised,ssrs_potential,her,her_ssrs \
#     hydra.sweep.dir=multirun/testbed_pointmaze_medium
# The arms go on the command line, after +experiment=: a sweeper puts its own params first, so an arm listed here
# would be composed before this file and the oracle arm's env (the dense twin) would lose to the env below.
# plain = the floor, oracle = plain on the dense twin, ssrs_potential at the pilot's scale (conf/arm/).
# Rerun the same command to continue an interrupted grid (sweep jobs auto-resume their directory), from a checkout
# of the same tag: summary.json records the code of every session, and RESULTS.md splits cells by it.
#
# The verdict rule, fixed before the runs (ssrs_torchrl/analysis/paired.py applies it as written):
# - primary score: AUC, the mean success over all 30 evaluations of a run; final-10 and final-3 beside it, deciding
#   nothing. Per seed, d = AUC(arm) − AUC(floor) at the same seed; G = mean(d) / mean(AUC(oracle) − AUC(floor)).
# - 95 % interval: percentile bootstrap over seeds, resampling (arm, floor, oracle) of one seed together.
# - helps:         G's interval lies above 0 and the exact one-sided sign-flip p (arm > floor) < 0.05.
# - does not help: G's interval lies below 0.25 ("hurts" if it also lies below 0 with p (arm < floor) < 0.05).
# - undecided:     otherwise. Undecided cells at 5 seeds go on to seeds 5-9 (with the floor and the oracle), and
#                  their verdict at 10 seeds is final:
#   python train.py -m hydra/launcher=local hydra.launcher.n_jobs=2 +experiment=testbed_pointmaze_medium \
#     hydra.sweep.dir=multirun/testbed_pointmaze_medium_seeds5-9 seed=5,6,7,8,9 +arm=plain,oracle,<the undecided arms>
# - her_ssrs is judged against her by the same rule on ΔG = mean(AUC(her_ssrs) − AUC(her)) / the same gap.
# - a reference seed is never replaced; only more seeds decide.
defaults:
  - override /env: pointmaze_medium
  - override /algo: ddpg
  - override /shaping: none  # the floor, where no +arm= is given

total_frames: 300000
eval_every: 10000
eval_episodes: 10
progress: false
checkpoint:
  every: 20000
hydra:
  sweeper:
    params:
      seed: 0,1,2,3,4  # outermost: the command line's +arm= list (above) varies inside each seed
