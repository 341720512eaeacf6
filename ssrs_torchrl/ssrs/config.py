"""Every SSRS knob in one place: :class:`SSRSConfig`, a dataclass (as BenchMARL's algorithm configs are) whose
fields carry their default and allowed range. The component takes it (``SSRS(..., config=SSRSConfig(p_u=0.2))``
or the same knobs as keyword arguments), the trainer's schema for ``shaping=ssrs`` is derived from it, and the
plug-in reads each field from the ``shaping/`` section by name. A new knob is its field here and its line in
``conf/shaping/ssrs.yaml`` (``tests/test_component.py`` checks that the two agree). Torch-free.
"""
from __future__ import annotations

from dataclasses import MISSING, dataclass, field, fields

from ssrs_torchrl.rules import PROBABILITY, Rule

#: the transforms SSRS can hand the replay buffer (see :class:`~ssrs_torchrl.ssrs.SSRS`)
MODES = ("sample", "buffer", "potential")
BASE_SUPERVISION = ("balanced", "uniform", "none")


def knob(default, kind: type, doc: str, **rule):
    """A field of :class:`SSRSConfig`: its default, its :class:`Rule` (kind and range) and one line of doc."""
    extra = {"default_factory": lambda: tuple(default)} if isinstance(default, (list, tuple)) else {"default": default}
    return field(**extra, metadata={"kind": kind, "doc": doc, "rule": rule})


@dataclass(frozen=True)
class SSRSConfig:
    """The knobs of :class:`~ssrs_torchrl.ssrs.SSRS`, each checked when the config is made.

    Examples:
        >>> SSRSConfig(p_u=0.2).p_u
        0.2
        >>> SSRSConfig(n_z=1)
        Traceback (most recent call last):
        ...
        ssrs_torchrl.errors.ConfigError: SSRS n_z=1 is not allowed: it must be an int >= 2.
    """

    n_z: int = knob(2, int, "N_z, the capacity of the reward set Z (the base reward and at least one other)", lo=2)
    threshold: float = knob(0.8, float, "λ: the confidence needed to shape a reward or pseudo-label", lo=0, hi=1,
                            lo_open=True)
    beta: float = knob(0.5, float, "β: L = L_QV + β·L_s + (1 − β)·L_r", **PROBABILITY)
    p_u: float = knob(0.1, float, "the share of sampled unlabelled transitions that may be shaped", **PROBABILITY)
    c: float = knob(0.5, float, "q = c·R_Q(s, a) + (1 − c)·R_V(s')", **PROBABILITY)
    base_supervision: str = knob("balanced", str, "unlabelled rows in L_r: balanced | uniform | none (the paper)",
                                 choices=BASE_SUPERVISION)
    monotonicity: bool = knob(True, bool, "include L_QV (false: the paper's SSRS-NST ablation)")
    strong_mask: bool = knob(False, bool, "also require max q_strong ≥ λ in L_s, as the paper writes")
    labelled_confidence_mask: bool = knob(False, bool, "the paper's indicator max q ≥ λ on L_r")
    base_weight: float = knob(1.0, float, "the weight of unlabelled rows in L_r (lower shapes more)", **PROBABILITY)
    target_shaped_fraction: float | None = knob(None, float, "φ*: the share of unlabelled rows held shaped (None: off)",
                                                nullable=True, **PROBABILITY)
    mode: str = knob("sample", str, "sample: shaped at every sample | buffer: Algorithm 1 | potential: F = γΦ(s') − Φ(s)",
                     choices=MODES)
    relabel_every: int = knob(1000, int, "buffer mode: env steps between relabelling passes", lo=1)
    adaptive_p_u: bool = knob(False, bool, "the authors' p_u schedule (relabel.adaptive_p_u)")
    gamma: float = knob(0.99, float, "potential mode: the backbone's discount γ", **PROBABILITY)
    potential_scale: float = knob(1.0, float, "potential mode: Φ's multiplier", lo=0, lo_open=True)
    update_every: int = knob(25, int, "backbone updates per estimator step", lo=1)
    update_every_env_steps: int | None = knob(None, int, "env steps per estimator step instead (None: update_every)",
                                              lo=1, nullable=True, optional=True)
    lr: float = knob(1e-3, float, "the estimator's Adam learning rate", lo=0, lo_open=True)
    hidden: tuple = knob((128, 64, 32), list, "MLP widths of both heads", lo=1)
    dropout: float = knob(0.2, float, "dropout of both heads while training", lo=0, hi=1, hi_open=True)
    labelled_capacity: int = knob(100_000, int, "size of the labelled store (rewarded transitions only)", lo=1)
    labelled_batch_size: int = knob(64, int, "labelled rows added to each estimator batch", lo=1)

    def __post_init__(self):
        for f in fields(self):
            value = getattr(self, f.name)
            self.rule(f.name).check_value(value, f"SSRS {f.name}")
            if f.metadata["kind"] is list:  # a list from a config file: a tuple, frozen like the default
                object.__setattr__(self, f.name, tuple(int(v) for v in value))

    @classmethod
    def rule(cls, name: str, **overrides) -> Rule:
        """The :class:`Rule` of field ``name`` (``overrides``: e.g. the choices a schema allows)."""
        meta = cls.__dataclass_fields__[name].metadata
        return Rule(name, meta["kind"], **{**meta["rule"], **overrides})

    @classmethod
    def rules(cls, exclude: tuple[str, ...] = (), **overrides: dict) -> tuple[Rule, ...]:
        """Every field's :class:`Rule` but ``exclude``'s; ``overrides``: per field, e.g. ``mode={"choices": (...)}``."""
        return tuple(cls.rule(f.name, **overrides.get(f.name, {})) for f in fields(cls) if f.name not in exclude)

    @classmethod
    def from_section(cls, section, **overrides) -> SSRSConfig:
        """The config of the fields a mapping (a ``shaping/`` section) holds, with ``overrides`` on top; the
        rest keep their defaults."""
        present = {f.name: section[f.name] for f in fields(cls) if f.name in section}
        return cls(**{**present, **overrides})

    @classmethod
    def defaults(cls) -> dict:
        """Each field's default."""
        return {f.name: f.default if f.default is not MISSING else f.default_factory() for f in fields(cls)}
