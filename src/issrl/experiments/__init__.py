"""Experiments: the paper's figures, the experiment loop with its runs on disk, task calibration."""

from issrl.experiments.calibration import CalibrationRow, calibrate, success_rate
from issrl.experiments.config import ShootConfig, load_config, save_config
from issrl.experiments.demo import run_scripted_demo
from issrl.experiments.runner import RunResult, read_metrics, run_shoot

__all__ = [
    "CalibrationRow",
    "RunResult",
    "ShootConfig",
    "calibrate",
    "load_config",
    "read_metrics",
    "run_scripted_demo",
    "run_shoot",
    "save_config",
    "success_rate",
]
