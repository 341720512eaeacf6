"""One config key's type and range (:class:`Rule`): what the Hydra schemas (:mod:`ssrs_torchrl.schema`) and the
library's own config dataclasses (:class:`ssrs_torchrl.ssrs.config.SSRSConfig`) check values against. Torch-free."""
from __future__ import annotations

from dataclasses import dataclass

from omegaconf import DictConfig, ListConfig, OmegaConf

from ssrs_torchrl.errors import ConfigError

_MISSING = object()
PROBABILITY = dict(lo=0.0, hi=1.0)


def check(ok: bool, message: str) -> None:
    if not ok:
        raise ConfigError(message)


@dataclass(frozen=True)
class Rule:
    """One config key, relative to its section: its type and allowed range or choices."""

    key: str
    kind: type
    lo: float | None = None
    hi: float | None = None
    lo_open: bool = False
    hi_open: bool = False
    choices: tuple = ()
    nullable: bool = False  # ``null`` is allowed too (the feature is off)
    optional: bool = False  # may be absent (a key added after runs were saved: absent reads as null, the old behaviour)

    def allowed(self) -> str:
        if self.kind is list:  # a list of ints (network widths), each >= lo
            return f"a non-empty list of int >= {self.lo:g}"
        if self.choices:
            return "one of " + ", ".join(map(str, self.choices))
        if self.lo is None and self.hi is None:
            return f"any {self.kind.__name__}"
        if self.hi is None:
            return f"an {self.kind.__name__} {'>' if self.lo_open else '>='} {self.lo:g}"
        left, right = "(" if self.lo_open else "[", ")" if self.hi_open else "]"
        return f"a {self.kind.__name__} in {left}{self.lo:g}, {self.hi:g}{right}"

    def check(self, node: DictConfig, prefix: str = "") -> None:
        """The key's value in a config section (``prefix`` names the section in the message)."""
        value = OmegaConf.select(node, self.key, default=_MISSING)
        if value is _MISSING and self.optional:
            return
        check(value is not _MISSING, f"{prefix + self.key} is missing; it must be {self.allowed()}.")
        self.check_value(value, prefix + self.key)

    def check_value(self, value, name: str) -> None:
        """``value`` of the key, which the message calls ``name``."""
        if value is None and self.nullable:
            return
        fail = f"{name}={value!r} is not allowed: it must be {self.allowed()}{' or null' if self.nullable else ''}."
        if self.kind is list:
            ints = isinstance(value, (list, tuple, ListConfig)) and len(value) > 0 and all(
                isinstance(v, int) and not isinstance(v, bool) for v in value)
            check(ints and min(value) >= self.lo, fail)
        elif self.kind is bool:
            check(isinstance(value, bool), fail)
        elif self.kind in (int, float):
            ok_type = isinstance(value, (int, float)) and not isinstance(value, bool)
            check(ok_type and (self.kind is float or float(value).is_integer()), fail)
            above = self.lo is None or (value > self.lo if self.lo_open else value >= self.lo)
            below = self.hi is None or (value < self.hi if self.hi_open else value <= self.hi)
            check(above and below, fail)
        elif self.kind is str:
            check(isinstance(value, str), fail)
        if self.choices:
            check(value in self.choices, fail)
