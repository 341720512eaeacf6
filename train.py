"""Train an agent: ``python train.py env=fetch_reach algo=ddpg shaping=ssrs``. See README.md."""
import logging
import sys

import hydra
from hydra.core.hydra_config import HydraConfig
from hydra.types import RunMode
from omegaconf import DictConfig

from ssrs_torchrl.cli import check_resume_argument, guard_streams, refusal, remove_if_untouched
from ssrs_torchrl.config import ConfigError, prepare_run, validate_config  # no torch: fast

log = logging.getLogger(__name__)


@hydra.main(config_path="conf", config_name="config", version_base="1.3")
def main(cfg: DictConfig) -> None:
    hydra_cfg = HydraConfig.get()
    multirun = hydra_cfg.mode == RunMode.MULTIRUN
    output_dir = hydra_cfg.runtime.output_dir
    try:
        # resume= / auto-resume / extending a run: which config, which directory, what the history records
        cfg, run_dir, history = prepare_run(cfg, output_dir, overrides=hydra_cfg.overrides.task, multirun=multirun)
        validate_config(cfg)  # bad input is refused before torch, envs or networks load
        if not cfg.verbose:
            from ssrs_torchrl.quiet import quiet_libraries

            quiet_libraries()
        from ssrs_torchrl.trainer import train

        train(cfg, run_dir, history=history)
    except (ConfigError, OSError) as err:
        message = refusal(err)
        if multirun:  # SystemExit would end the whole sweep (Hydra's run_job catches Exception): fail this cell only
            log.error("error: %s", message)
            raise
        remove_if_untouched(output_dir)  # a refused command leaves no empty run directory behind
        print(f"error: {message}", file=sys.stderr)
        sys.exit(2)


if __name__ == "__main__":
    guard_streams()  # a closed pipe (`| tee` gone after Ctrl-C) must never cost the checkpoint
    check_resume_argument(sys.argv[1:])  # before Hydra creates (or fails to log into) that directory
    main()
