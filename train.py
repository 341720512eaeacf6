"""Train an agent from the checkout: ``python train.py env=fetch_reach algo=ddpg shaping=ssrs``. See README.md.
The installed command ``ssrs-train`` is the same, on the configs installed with the package."""
import hydra
from omegaconf import DictConfig

from ssrs_torchrl.train.cli import launch, run


@hydra.main(config_path="conf", config_name="config", version_base="1.3")  # this checkout's conf/, edits included
def main(cfg: DictConfig) -> None:
    run(cfg)


if __name__ == "__main__":
    launch(main)
