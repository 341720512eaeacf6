"""Train an agent: ``python train.py env=fetch_reach algo=ddpg shaping=ssrs``. See README.md."""
import sys

import hydra
from hydra.core.hydra_config import HydraConfig
from omegaconf import DictConfig

from ssrs_torchrl.config import ConfigError, resolve_resume, validate_config  # no torch: fast


@hydra.main(config_path="conf", config_name="config", version_base="1.3")
def main(cfg: DictConfig) -> None:
    try:
        cfg, run_dir = resolve_resume(cfg, HydraConfig.get().runtime.output_dir)
        validate_config(cfg)  # bad input is refused before torch, envs or networks load
        from ssrs_torchrl.trainer import train

        train(cfg, run_dir)
    except ConfigError as err:
        print(f"error: {err}", file=sys.stderr)
        sys.exit(2)


if __name__ == "__main__":
    main()
