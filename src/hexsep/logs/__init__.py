"""Separating real flight logs: CSV files and ROS 2 / ROS 1 bags (``hexsep separate``).

    result = separate_log("flight.bag", out="results/flight", phases="auto")
    result.summary["methods"]            # per method: RMSE (if a ground truth), diagnostics

Readers resample every signal onto the separation grid (zero-order hold, docs/logs.md),
:mod:`hexsep.logs.phases` finds the phases, :func:`replay_methods` runs the methods.
"""

from hexsep.logs.bag_writer import BagWriter, write_estimate_bag, write_run_bag
from hexsep.logs.csv_log import read_csv_log
from hexsep.logs.phases import PhasePlan, auto_phases, given_phases, parse_phases
from hexsep.logs.replay import MethodReplay, replay_methods
from hexsep.logs.rosbag_log import read_bag_log
from hexsep.logs.separate_log import LogResult, default_methods, separate_log
from hexsep.logs.signals import LogSignals

__all__ = [
    "BagWriter",
    "LogResult",
    "LogSignals",
    "MethodReplay",
    "PhasePlan",
    "auto_phases",
    "default_methods",
    "given_phases",
    "parse_phases",
    "read_bag_log",
    "read_csv_log",
    "replay_methods",
    "separate_log",
    "write_estimate_bag",
    "write_run_bag",
]
