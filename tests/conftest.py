"""Shared fixtures: scenarios and one full closed-loop run reused by several tests."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import settings
from threadpoolctl import threadpool_limits

from hexsep.scenario import LoadScenario
from hexsep.simulate import Simulate

# The suite gives the same answer on every machine it can: one BLAS / OpenMP thread (a
# threaded reduction may sum in another order on another core count), and Hypothesis's
# examples drawn from a fixed seed rather than the clock. What still differs between CPUs
# (OpenBLAS picks its kernels by the processor) is kept out of the tests' bounds: a bound is
# derived from the maths with a margin, never tuned to one machine's last digits.
threadpool_limits(1)
settings.register_profile("deterministic", derandomize=True, print_blob=True)
settings.load_profile("deterministic")


@pytest.fixture(scope="session")
def wind_45_run():
    """The default scenario over the whole thesis trajectory (about a minute of wall time)."""
    return Simulate(LoadScenario("wind_45"), plots=False)


@pytest.fixture(scope="session")
def no_disturbance_push_run():
    """No wind, up to the middle of sinus1: hover, approach and a steady push."""
    return Simulate(LoadScenario("no_disturbance", overrides=["{duration: 30.0}"]), plots=False)


@pytest.fixture(scope="session")
def true_forces_at_the_observer_rate():
    """gust_45 with the tether on, to 23 s (first contact near 19.7 s): the closed loop stepped
    one control period T at a time from 17 s, the true forces read at every step as the
    oracle's update at that step reads them, then the run's time series.

    Drake applies the plant's step (an unrestricted update) before the discrete updates of the
    same instant, so the update at k T sees the plant after its step and every other block
    (rotors, wind field, air model) before its own update at k T. The 20 Hz log cannot give
    this (20 observer steps per sample), so a copy of the context taken before the updates at
    k T gets the plant's state after them, and the truth is read on that copy: the contact
    force from the contact sensor (ContactResults, not the generalized contact force the
    oracle reads), the air and tether forces in W and the attitude. Returns {"T", "gain",
    "t" (k T) and "F_inte_B", "F_aero_W", "F_tether_W", "q_WB" one row per step, "series"}.
    """
    from pydrake.systems.analysis import Simulator

    from hexsep.diagram import MakeClosedLoop
    from hexsep.simulate import collect_series

    scenario = LoadScenario("gust_45", overrides=["{duration: 23.0}", "{tether: {enabled: true}}"])
    loop = MakeClosedLoop(scenario)
    simulator = Simulator(loop.diagram)
    context = simulator.get_mutable_context()
    loop.SeedContext(context)
    plant = loop.subsystem("hexarotor").GetSubsystemByName("plant")
    copy = loop.diagram.CreateDefaultContext()
    ports = {"F_inte_B": ("interaction_sensor", "interaction_wrench"),
             "F_aero_W": ("wind", "F_aero_W"), "F_tether_W": ("tether", "F_tether_W"),
             "q_WB": ("hexarotor", "state")}
    reads = {name: (loop.subsystem(system).GetOutputPort(port),
                    loop.subsystem(system).GetMyContextFromRoot(copy))
             for name, (system, port) in ports.items()}
    T = scenario.controller.period
    simulator.Initialize()
    first, last = round(17.0 / T), round(23.0 / T)
    simulator.AdvanceTo(first * T)
    rows = {name: [] for name in ports}
    for k in range(first, last):
        copy.SetTimeStateAndParametersFrom(context)  # before the updates at k T
        simulator.AdvanceTo((k + 1) * T)
        plant.GetMyMutableContextFromRoot(copy).SetStateAndParametersFrom(
            plant.GetMyContextFromRoot(context))  # the plant after its step at k T
        for name, (port, port_context) in reads.items():
            rows[name].append(port.Eval(port_context).copy())
    out = {name: np.array(values) for name, values in rows.items()}
    out["F_inte_B"] = out["F_inte_B"][:, 3:]
    out["q_WB"] = out["q_WB"][:, :4]
    out.update(T=T, gain=np.asarray(scenario.observer.gain[3:], float),
               t=np.arange(first, last) * T, series=collect_series(loop, context))
    return out
