# Semi-Supervised Reward Shaping. Symbols follow the paper (Methodology, Algorithm 1).
name: ssrs
_registry_:  # builder, schema and requirements of this method (ssrs_torchrl/registry.py)
  builder: ssrs_torchrl.train.shaping.ssrs:SSRSShaping
  schema: ssrs_torchrl.schema:SSRS
  requires: {sparse_reward: true}
  why: "SSRS infers the rewards of the transitions that carry r0"
n_z: ${env.n_z}         # N_z, capacity of the reward set Z (>= 2)
threshold: 0.8          # λ in (0, 1]: confidence needed to shape a reward / to pseudo-label
beta: 0.5               # β in [0, 1]: L = L_QV + β·L_s + (1−β)·L_r
p_u: 0.1                # probability that a sampled unlabelled transition is shaped
c: 0.5                  # q = c·R_Q(s,a) + (1−c)·R_V(s')
base_supervision: balanced  # balanced | uniform | none (none = the literal paper; it collapses)
monotonicity: true      # include L_QV (false = the paper's SSRS-NST ablation)
strong_mask: false      # also require max q_strong >= λ in L_s, as the paper writes
labelled_confidence_mask: false  # the paper's indicator max q >= λ on L_r
base_weight: 1.0        # the dial: weight of unlabelled rows in L_r (1 = balanced, 0 = the literal paper); lower shapes more
target_shaped_fraction: null  # φ*: hold this share of the sampled unlabelled rows shaped (<= p_u; null: off, 0: none;
                              # >= 0.05 / batch_size: the quantile is pooled over the candidates of up to 1000 batches)
mode: sample            # sample: shaped afresh at every sample | buffer: Algorithm 1, persisted in storage
relabel_every: 1000     # buffer mode: env steps between relabelling passes over the stored transitions
adaptive_p_u: false     # the authors' p_u schedule (0.01 until 50 labelled, then min(10·N_r/|D|, 0.1), 8· after 1/3)
update_every: 25        # K: one estimator step every K backbone updates (25: once per 50-step Fetch episode at utd 0.5, the paper's once per episode)
update_every_env_steps: null  # or one estimator step every this many env steps (50: once per Fetch episode, as the paper); null: update_every
lr: 1e-3                # Adam learning rate of the estimator
hidden: [128, 64, 32]   # MLP widths of both heads
dropout: 0.2            # dropout of both heads while training (off at inference)
labelled_capacity: 100000    # size of the labelled store (rewarded transitions only); never above buffer_size
labelled_batch_size: 64      # labelled rows added to each estimator batch
