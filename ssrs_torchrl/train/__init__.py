"""The training loop's wing: everything ``python train.py`` runs around the method and the backbones.

- the loop: :mod:`.loop` (one run), :mod:`.population` (K seeds in one process), :mod:`.cli` (the Hydra entry point),
  :mod:`.config` (composing and checking a run's config);
- the shaping plug-ins, by kind, in :mod:`.shaping`: the interface and ``none``, SSRS, its potential, HER and
  HER + SSRS, SORS, RCP, the placebo;
- what keeps a run whole: :mod:`.checkpointing`, :mod:`.rundir`, :mod:`.stopping`, :mod:`.provenance`,
  :mod:`.launchers`;
- what reads runs: :mod:`.evaluate`, :mod:`.status`, :mod:`.runs`, :mod:`.probe`.

The method itself (:mod:`ssrs_torchrl.ssrs`) imports nothing from here: it drops into any TorchRL loop.
"""
