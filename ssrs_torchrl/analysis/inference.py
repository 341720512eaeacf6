"""Reward inference, SSRS against a supervised estimator: how many hidden rewards each one recovers and at
what false-positive rate, on a synthetic positive-unlabelled task and on runs' held-out transitions.

The synthetic task: a 2-d state, a rewarded disc ‖s'‖ < 0.25 (≈ 5 % of transitions). A ``hidden``
share of the truly rewarded transitions is reported with r0, as a sparse reward leaves most of the
informative transitions unlabelled. An estimator is trained with the real :class:`SSRSLoss`, views and
:class:`ShapedFractionController` on the reported rewards, then scored on fresh transitions against the
truth: ``recall_hidden`` (hidden positives decoded as rewarded: what shaping is for), ``fpr`` (true
negatives decoded as rewarded: noise) and ``shaped`` (share of the reported-r0 rows decoded as rewarded).

    python -m ssrs_torchrl.analysis.inference                 # the synthetic table
    python -m ssrs_torchrl.analysis.inference runs/ multirun/ --landing landing.png  # plus those runs' held-out
                                                      # table and where their shaping lands
"""
from __future__ import annotations

import argparse
import json
import math
from dataclasses import dataclass, field
from pathlib import Path

import torch
from tensordict import TensorDict

from ssrs_torchrl.ssrs.augment import EntropyAugmentation, GaussianNoise
from ssrs_torchrl.ssrs.control import ShapedFractionController
from ssrs_torchrl.ssrs.diagnostics import BINS
from ssrs_torchrl.ssrs.estimator import RewardEstimator, RewardSet
from ssrs_torchrl.ssrs.objectives import SSRSLoss


@dataclass(frozen=True)
class Variant:
    """An estimator setting; ``loss`` goes to :class:`SSRSLoss`, ``target`` to the controller."""

    name: str
    loss: dict = field(default_factory=dict)
    target: float | None = None


#: SSRS as configured by default, dialled two ways, and the supervised estimator (β = 0, no L_QV)
VARIANTS = (
    Variant("ssrs"),
    Variant("ssrs base_weight=0.1", {"base_weight": 0.1}),
    Variant("ssrs target_shaped_fraction=0.02", target=0.02),
    Variant("supervised (beta=0, no L_QV)", {"beta": 0.0, "monotonicity": False}),
)


def make_pu_task(n: int, generator: torch.Generator, *, hidden: float = 0.5) -> TensorDict:
    """``n`` transitions with the true reward at ``("next", "reward_true")`` and the reported one (a
    ``hidden`` share of the rewarded rows reported as 0) at ``("next", "reward")``."""
    s = torch.rand(n, 2, generator=generator) * 2 - 1
    s_next = s + 0.05 * torch.randn(n, 2, generator=generator)
    true = (s_next.norm(dim=-1, keepdim=True) < 0.25).float()
    reported = true * (torch.rand(n, 1, generator=generator) >= hidden)
    return TensorDict({"state": s, "action": torch.zeros(n, 1), ("next", "state"): s_next,
                       ("next", "reward"): reported, ("next", "reward_true"): true}, [n])


def train_estimator(variant: Variant, *, steps: int = 600, seed: int = 0, hidden: float = 0.5, p_u: float = 1.0,
                    threshold: float = 0.8, trace: bool = False):
    """Train on the reported rewards as the plug-in does (sampled batch + labelled rows, weak and strong
    views, relabel-time decoding through the controller). Returns (estimator, controller, per-step
    shaped share of the sampled unlabelled rows if ``trace``)."""
    torch.manual_seed(seed)
    g = torch.Generator().manual_seed(seed)
    z = RewardSet(2, base_reward=0.0)
    z.update(torch.tensor([1.0]))
    est = RewardEstimator(2, 1, z, hidden=(64, 64), dropout=0.0, threshold=threshold)
    loss_fn = SSRSLoss(est, **variant.loss)
    controller = ShapedFractionController(variant.target, p_u=p_u)
    opt = torch.optim.Adam(est.parameters(), lr=3e-3)
    views = [GaussianNoise(sigma=0.05, seed=seed), EntropyAugmentation(n_chunks=2, seed=seed)]
    data = make_pu_task(20_000, g, hidden=hidden)
    labelled = data[data["next", "reward"].squeeze(-1) > 0]
    shares = []
    for _ in range(steps):
        batch = data[torch.randint(len(data), (256,), generator=g)]
        unl = batch["next", "reward"].reshape(-1) == 0
        pick = unl & (torch.rand(unl.shape, generator=g) < p_u)
        log_q = est.infer_log_q(batch["state"][pick], batch["action"][pick], batch["next", "state"][pick])
        shaped = controller.decode(log_q, z, threshold, p_u=p_u) != z.base_reward
        if trace:
            shares.append(shaped.sum().item() / max(int(unl.sum()), 1))
        batch = torch.cat([batch, labelled[torch.randint(len(labelled), (64,), generator=g)]])
        for view in views:
            batch = view(batch)
        opt.zero_grad()
        out = loss_fn(batch)
        sum(v for k, v in out.items() if k.startswith("loss_")).backward()
        opt.step()
    return est, controller, shares


def score(est: RewardEstimator, controller: ShapedFractionController, test: TensorDict) -> dict:
    log_q = est.infer_log_q(test["state"], test["action"], test["next", "state"])
    positive = controller.decode(log_q, est.reward_set, est.threshold, update=False) != 0
    true = test["next", "reward_true"].reshape(-1) > 0
    reported = test["next", "reward"].reshape(-1) > 0
    hidden = true & ~reported
    return {"recall_hidden": positive[hidden].float().mean().item(), "recall_reported": positive[reported].float().mean().item(),
            "fpr": positive[~true].float().mean().item(), "shaped": positive[~reported].float().mean().item()}


def synthetic_table(variants=VARIANTS, *, seeds=(0, 1, 2), steps: int = 600, hidden: float = 0.5) -> list[dict]:
    rows = []
    for variant in variants:
        scores = []
        for seed in seeds:
            est, ctrl, _ = train_estimator(variant, steps=steps, seed=seed, hidden=hidden)
            scores.append(score(est, ctrl, make_pu_task(20_000, torch.Generator().manual_seed(1000 + seed), hidden=hidden)))
        mean = {k: sum(s[k] for s in scores) / len(scores) for k in scores[0]}
        rows.append({"variant": variant.name, **mean})
    return rows


HELDOUT = ("ssrs/heldout_recall", "ssrs/heldout_specificity", "ssrs/lift_d1", "ssrs/lift_d4", "ssrs/lift_d16")


def last_evaluations(roots: list[Path]) -> dict[tuple, list[dict]]:
    """The last evaluation of every SSRS run under ``roots``, grouped by (env, estimator variant, budget)."""
    from omegaconf import OmegaConf

    groups: dict[tuple, list[dict]] = {}
    for path in sorted(p for root in roots for p in Path(root).glob("**/summary.json")):
        summary = json.loads(path.read_text())
        if summary.get("shaping") != "ssrs" or not summary.get("eval_history"):
            continue
        run_cfg = OmegaConf.load(path.parent / "config.yaml")
        cfg, budget = run_cfg.shaping, int(run_cfg.get("total_frames") or summary["env_steps"])
        variant = "supervised" if cfg.beta == 0 and not cfg.monotonicity else "ssrs"
        if cfg.get("base_weight", 1.0) != 1.0:
            variant += f" base_weight={cfg.base_weight}"
        if cfg.get("target_shaped_fraction") is not None:
            variant += f" target={cfg.target_shaped_fraction}"
        groups.setdefault((summary["env"], variant, budget), []).append(summary["eval_history"][-1])
    return groups


def heldout_table(roots: list[Path]) -> list[dict]:
    """The last evaluation's held-out metrics of each run under ``roots``, averaged per (env, variant, budget)
    over the runs that report them (a lift is absent, or NaN, where its rollouts had no baseline)."""
    rows = []
    for (env, variant, budget), lasts in sorted(last_evaluations(roots).items()):
        row = {"env": env, "variant": variant, "budget": budget, "runs": len(lasts)}
        for key in HELDOUT:
            values = [h[key] for h in lasts if key in h and math.isfinite(h[key])]
            row[key.split("/")[-1]] = sum(values) / len(values) if values else float("nan")
        rows.append(row)
    return rows


def plot_landing(roots: list[Path], path: Path) -> None:
    """Shaped share of held-out unlabelled transitions per distance to the next reward, one line per
    (env, variant), mean over runs of their last evaluation."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 4))
    for (env, variant, budget), lasts in sorted(last_evaluations(roots).items()):
        shares = [[h.get(f"ssrs/landing/{b}", float("nan")) for b in BINS] for h in lasts]
        ax.plot(BINS, torch.tensor(shares).nanmean(0).tolist(), marker="o",
                label=f"{env} / {variant} @ {budget:,} (n={len(lasts)})")
    ax.set_xlabel("steps to the next env reward")
    ax.set_ylabel("shaped share of unlabelled transitions")
    ax.set_yscale("symlog", linthresh=1e-3)
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=120)


def format_table(rows: list[dict]) -> str:
    if not rows:
        return "(no runs)"
    cols = list(rows[0])
    cell = lambda v: f"{v:.3f}" if isinstance(v, float) else str(v)  # noqa: E731
    lines = ["| " + " | ".join(cols) + " |", "|" + "---|" * len(cols)]
    lines += ["| " + " | ".join(cell(r[c]) for c in cols) + " |" for r in rows]
    return "\n".join(lines)


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("runs", nargs="*", type=Path, help="run or sweep directories for the held-out table")
    parser.add_argument("--steps", type=int, default=600, help="estimator updates per synthetic run")
    parser.add_argument("--seeds", type=int, default=3)
    parser.add_argument("--hidden", type=float, default=0.5, help="share of rewarded transitions reported as r0")
    parser.add_argument("--landing", type=Path, help="with runs: draw where their shaping lands to this image")
    parser.add_argument("--no-synthetic", action="store_true", help="only the runs' table")
    args = parser.parse_args(argv)
    torch.set_num_threads(1)
    if not args.no_synthetic:
        print(f"Synthetic positive-unlabelled task ({args.hidden:.0%} of rewards hidden, {args.steps} updates, "
              f"{args.seeds} seeds):\n")
        print(format_table(synthetic_table(seeds=range(args.seeds), steps=args.steps, hidden=args.hidden)))
    if args.runs:
        print("\nHeld-out evaluation transitions (last evaluation, mean over runs):\n")
        print(format_table(heldout_table(args.runs)))
        if args.landing:
            plot_landing(args.runs, args.landing)
            print(f"\nlanding plot written to {args.landing}")


if __name__ == "__main__":
    main()
