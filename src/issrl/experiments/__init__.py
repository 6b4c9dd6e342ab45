"""Experiments: calibration of the task and the demonstration run (later: one function per figure)."""

from issrl.experiments.calibration import CalibrationRow, calibrate, success_rate
from issrl.experiments.demo import run_scripted_demo

__all__ = ["CalibrationRow", "calibrate", "run_scripted_demo", "success_rate"]
