"""The one exception users see for bad input."""


class ConfigError(ValueError):
    """A config value that cannot work; the message names the key and the fix."""


class NonFiniteLossError(FloatingPointError):
    """A loss term or gradient went NaN/inf; raised before the optimiser step, so no weight changed."""


def check_finite(terms: dict, where: str, step: int) -> None:
    """Raise :class:`NonFiniteLossError` naming the first non-finite term of ``terms``."""
    import torch

    for name, value in terms.items():
        if not torch.isfinite(value).all():
            raise NonFiniteLossError(
                f"{where}: {name} is {value.detach().flatten()[0].item()} at update {step}; the weights were not "
                "updated. Lower the learning rate or check the rewards fed to the loss."
            )


def require_keys(td, keys, where: str, hint: str) -> None:
    """Raise a ``KeyError`` naming the first of ``keys`` that the TensorDict ``td`` lacks, what ``td`` holds, and
    ``hint`` (what produces the entry, or which argument names it)."""
    for key in keys:
        if td.get(key, None) is None:
            held = ", ".join(sorted(str(k) for k in td.keys(True, True)))
            raise KeyError(f"{where}: the batch has no entry {key!r} ({hint}). It holds: {held}.")
