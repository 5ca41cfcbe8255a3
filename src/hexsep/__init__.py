"""hexsep: a Drake simulator of a fully-actuated hexarotor pushing on a wall in wind.

Public API: scenarios (:func:`LoadScenario`), the closed loop (:func:`MakeClosedLoop`),
one run (:func:`Simulate`), and the separation core (:mod:`hexsep.separation`).
"""

from hexsep.diagram import ClosedLoop, MakeClosedLoop
from hexsep.params import ConfigError, HexarotorParams, WallParams, WindParams
from hexsep.scenario import LoadScenario, Scenario, ScenarioNames

__version__ = "0.1.0"

__all__ = [
    "ClosedLoop", "ConfigError", "HexarotorParams", "LoadScenario", "MakeClosedLoop",
    "Scenario", "ScenarioNames", "WallParams", "WindParams", "__version__",
]
