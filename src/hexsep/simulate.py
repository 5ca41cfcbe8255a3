"""One closed-loop run: simulate, collect the time series, compute metrics, write results."""

from __future__ import annotations

import os
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from pydrake.systems.analysis import Simulator

from hexsep.diagram import ClosedLoop, MakeClosedLoop
from hexsep.errors import ConfigError
from hexsep.metrics import force_control_metrics, separation_metrics
from hexsep.outputs import file_sizes, staged_dir
from hexsep.physics.kinematics import (
    express_in_body,
    rotation_from_quaternion,
    rpy_from_rotation,
    tilt_angle,
)
from hexsep.physics.trajectory import PHASE_NAMES, phase_start_times
from hexsep.results import write_series, write_summary, write_text
from hexsep.scenario import Scenario, ScenarioHash, SeparationParams, believed_model
from hexsep.separation import ESTIMATORS
from hexsep.separation.model import model_summary
from hexsep.separation.phases import CALIBRATION, INTERACTION, phase_config
from hexsep.separation.replay import BASELINE, replay_errors, replay_methods, same_outputs
from hexsep.separation.stream import body_velocities

MAX_DISTANCE = 100.0  # [m] from the origin before a run counts as diverged
MAX_TILT = np.deg2rad(60.0)  # [rad] body z from world z before a run counts as diverged
CHECK_INTERVAL = 0.1  # [s] simulated time between divergence checks and progress updates


class SimulationDiverged(RuntimeError):
    """The state blew up (NaN, |p| > 100 m or tilt > 60 deg); ``time`` says when [s]."""

    def __init__(self, time: float, reason: str):
        super().__init__(f"simulation diverged at t = {time:.3f} s: {reason}")
        self.time = time
        self.reason = reason


class SimulationInterrupted(KeyboardInterrupt):
    """Ctrl-C (SIGINT) stopped the run at ``time`` [s]; nothing was written."""

    def __init__(self, time: float):
        super().__init__(f"interrupted at t = {time:.3f} s")
        self.time = time


@dataclass
class RunResult:
    """What one run produced: time series, JSON summary, and files written."""

    scenario: Scenario
    series: dict
    summary: dict
    files: list[Path] = field(default_factory=list)
    loop: ClosedLoop | None = None
    separator_state: object = None  # the separator's final SeparatorState (buffers, fit)
    # Each method's F_inte_hat (n, 3) [N] in B from the summary's replay ({} if none).
    estimates: dict = field(default_factory=dict)


def _inside(path: Path, folder: Path) -> bool:
    return Path(os.path.abspath(folder)) in Path(os.path.abspath(path)).parents


def divergence(x: np.ndarray) -> str | None:
    """Why the free-body state ``x`` counts as diverged, or None."""
    if not np.all(np.isfinite(x)):
        return "state is not finite"
    if np.linalg.norm(x[4:7]) > MAX_DISTANCE:
        return f"|p_WB| = {np.linalg.norm(x[4:7]):.1f} m > {MAX_DISTANCE:.0f} m"
    tilt = tilt_angle(rotation_from_quaternion(x[0:4]))
    if tilt > MAX_TILT:
        return f"attitude tilted {np.degrees(tilt):.1f} deg > 60 deg"
    return None


def collect_series(loop: ClosedLoop, context) -> dict:
    """The logged signals as the time series of SPEC §5 (arrays with one row per sample)."""
    times, logs = loop.logs(context)
    n = times.size
    data = {name: samples.T for name, samples in logs.items()}
    t = times.copy()
    # What the vehicle sensed (its pose, twist and rotor speeds: what a flight log holds and
    # what the methods read, in the loop and in the replays); the plant's own state gives the
    # truth quantities (the tip's position, the forces in B). Equal with ideal sensors.
    x_true = data["state"]
    x = data["sensed_state"]
    R_WB = np.array([rotation_from_quaternion(q) for q in x[:, 0:4]]).reshape(n, 3, 3)
    R_WB_true = R_WB if np.array_equal(x[:, 0:4], x_true[:, 0:4]) else np.array(
        [rotation_from_quaternion(q) for q in x_true[:, 0:4]]).reshape(n, 3, 3)  # ideal: equal
    # Row by row with the separator block's own function, so the log equals its inputs.
    velocities = np.array([body_velocities(row) for row in x]).reshape(n, 2, 3)
    return {
        "t": t,
        "phase": data["phase"][:, 0].copy(),
        "flight_phase": data["flight_phase"][:, 0].copy(),
        "p_WB": x[:, 4:7].copy(),
        "rpy_WB": np.array([rpy_from_rotation(R) for R in R_WB]).reshape(n, 3),
        "p_WD": data["p_WD"].copy(),
        "F_obse": data["wrench_obse"][:, 3:].copy(),
        "tau_obse": data["wrench_obse"][:, :3].copy(),
        "F_inte": data["wrench_inte"][:, 3:].copy(),
        "F_aero": express_in_body(R_WB_true, data["F_aero_W"]),
        "F_tether": express_in_body(R_WB_true, data["F_tether_W"]),
        "tau_aero": data["tau_aero_B"].copy(),
        "v_wind_W": data["v_wind_W"].copy(),
        "rotor_power": data["rotor_power"].copy(),
        "F_inte_hat": data["F_inte_hat"].copy(),
        "F_aero_hat": data["F_aero_hat"].copy(),
        "rotor_speeds": data["sensed_rotor_speeds"].copy(),
        "p_WE": x_true[:, 4:7] + R_WB_true @ np.asarray(loop.scenario.hexarotor.p_BE, dtype=float),
        "F_push_d": data["F_push_d"][:, 0].copy(),
        "push": -(R_WB_true @ data["wrench_inte"][:, 3:, None])[:, 1, 0],
        "push_hat": data["force_loop"][:, 3].copy(),
        "push_offset": data["p_WD_offset"][:, 1].copy(),
        "contact_lost": data["force_loop"][:, 0].copy(),
        "feedback_held": data["force_loop"][:, 4].copy(),
        "q_WB": x[:, 0:4].copy(),
        "w_B": velocities[:, 0],
        "v_B": velocities[:, 1],
        "F_inte_filt": data["F_inte_filt"].copy(),
        "F_dist_filt": data["F_dist_filt"].copy(),
    }


def _first_time(series: dict, phase: int) -> float | None:
    hits = np.flatnonzero(series["phase"] >= phase)
    return float(series["t"][hits[0]]) if len(hits) else None


def plant_equivalents(scenario: Scenario) -> dict:
    """The plant's values of the parameters ``aero_ident`` identifies, in its units: the drag
    scales as plant / believed, kappa and the offsets as they are (for the summary only)."""
    a, b = scenario.aero, believed_model(scenario)
    out = {"drag_area_scale": a.drag_area[0] / b.drag_area[0] if b.drag_area[0] else None,
           "rotor_drag_scale": a.rotor_drag / b.rotor_drag if b.rotor_drag else None,
           "rotor_inflow_drag_scale": (a.rotor_inflow_drag / b.rotor_inflow_drag
                                       if b.rotor_inflow_drag else None),
           "induced_power_factor": a.induced_power_factor}
    out.update({f"power_offset_{i + 1}": v for i, v in enumerate(a.power_offset)})
    return out


DEFAULT_METHOD = SeparationParams().method
"""The project's default method: the one a scenario that names none runs in the loop."""


def airspeed_air(scenario: Scenario) -> bool:
    """Whether the scenario's air force follows the vehicle's airspeed: an airspeed wind, a
    fan or the wall's air (the thesis's wind is a force with no velocity)."""
    return ((scenario.wind.enabled and scenario.wind.model == "airspeed")
            or scenario.fan.enabled or scenario.wall_air.enabled)


def not_applicable(scenario: Scenario, method: str) -> str:
    """Why ``method`` has nothing to work with in ``scenario`` ('' when it has): a method
    that reads the power telemetry finds the airspeed from it and the air force from the
    airspeed, which says nothing where the air force does not follow the airspeed."""
    if "rotor_power" in ESTIMATORS[method].reads and not airspeed_air(scenario):
        wind = (f"wind.model {scenario.wind.model}: eq. 4.4's force, no airspeed"
                if scenario.wind.enabled else "no wind, no fan, no wall air")
        return ("it finds the airspeed from the power telemetry, but this scenario's air "
                f"force does not follow the airspeed ({wind})")
    return ""


def _compare_methods(scenario: Scenario, series: dict) -> tuple[dict, dict]:
    runs = replay_methods(series, sorted(ESTIMATORS), seed=scenario.seed,
                          config=phase_config(scenario), model=believed_model(scenario))
    out = replay_errors(series, runs, seed=scenario.seed, model=believed_model(scenario))
    for entry in out.values():
        if isinstance(entry.get("identification"), dict):
            entry["identification"]["plant"] = plant_equivalents(scenario)
    estimates = {m: run.replay.F_inte_hat for m, run in runs.items() if run.replay is not None}
    # The reference first, then the project's default and the loop's method: an equal output
    # is named after the first of these it equals.
    first = [BASELINE, DEFAULT_METHOD, scenario.separation.method]
    order = list(dict.fromkeys([*first, *sorted(ESTIMATORS)]))
    same = same_outputs({m: run.replay for m, run in runs.items() if run.replay is not None},
                        np.asarray(series["phase"]) == INTERACTION, order=order)
    for method, entry in out.items():
        entry["same_as"] = same.get(method)
        entry["not_applicable"] = not_applicable(scenario, method) or None
    return out, estimates


def _other_fit(separator_state) -> dict | None:
    """The fit of a method whose fit is not a 3-D ICA (wrench6, online_ica, ...), as a dict."""
    fit = getattr(separator_state.stream.method, "fit", None)
    if fit is None or separator_state.diagnostics is not None or not hasattr(fit, "to_dict"):
        return None
    return fit.to_dict()


def summarize(
    scenario: Scenario, series: dict, *, separator_state, wall_time: float, simulated: float,
    diverged: SimulationDiverged | None, replay_methods: bool = True,
    methods: dict | None = None,
) -> dict:
    """The JSON summary: metrics, separation diagnostics, phase times, speed.

    ``replay_methods`` False leaves ``methods`` empty (``methods_replayed`` False): a study
    that replays the methods itself (``hexsep compare``) does not pay for it twice.
    ``methods``: the replay's entries when the caller made it (else replayed here).
    """
    starts = phase_start_times(scenario.trajectory)
    interaction = series["phase"] == INTERACTION
    diagnostics = separator_state.diagnostics
    return {
        "scenario": scenario.name,
        "description": scenario.description,
        "seed": scenario.seed,
        "scenario_hash": ScenarioHash(scenario),
        "simulated_time": simulated,
        "wall_time": wall_time,
        "real_time_factor": simulated / wall_time if wall_time > 0 else None,
        "diverged": None if diverged is None else {"time": diverged.time,
                                                   "reason": diverged.reason},
        "trajectory_phases": {name: float(starts[i]) for i, name in enumerate(PHASE_NAMES)},
        "separation_phases": {
            "calibration_start": _first_time(series, CALIBRATION),
            "interaction_start": _first_time(series, INTERACTION),
        },
        "mean_F_inte_interaction": (
            series["F_inte"][interaction].mean(axis=0) if interaction.any() else None
        ),
        "metrics": separation_metrics(series),
        "force_control": {"feedback": scenario.force_control.feedback,
                          "feedforward": scenario.controller.feedforward,
                          **force_control_metrics(series)},
        "methods": (methods if methods is not None
                    else _compare_methods(scenario, series)[0]
                    if interaction.any() and replay_methods else {}),
        "methods_replayed": replay_methods,
        "default_method": DEFAULT_METHOD,
        # What the methods believed, beside the plant's values they stand for.
        "estimator_model": {"believed": model_summary(believed_model(scenario)),
                            "plant": model_summary(believed_model(scenario, exact=True))},
        "separation": {
            "method": scenario.separation.method,
            "fitted": separator_state.fitted,
            "failure": separator_state.failure,
            "bad_samples": separator_state.stream.bad_samples,
            "events": list(separator_state.stream.events),
            "samples_prio": len(separator_state.F_prio),
            "samples_cali": len(separator_state.F_cali),
            "diagnostics": None if diagnostics is None else diagnostics.to_dict(),
            "fit": _other_fit(separator_state),
        },
    }


def Simulate(
    scenario: Scenario, *, out_dir: str | Path | None = None, meshcat=None,
    record: str | Path | None = None, progress: bool = False, plots: bool = True,
    realtime_rate: float = 0.0, replay_methods: bool = True,
) -> RunResult:
    """Runs ``scenario`` in closed loop and writes its results under ``out_dir`` (if given).

    Writes ``timeseries.csv``, ``summary.json`` (with every method replayed on the run,
    unless ``replay_methods`` is False), PNG plots (``plots``) and, with
    ``record``, a self-contained Meshcat replay. A run that diverges still
    writes what it computed, then raises :class:`SimulationDiverged`.
    """
    if record is not None and meshcat is None:
        from pydrake.geometry import Meshcat

        meshcat = Meshcat()
    try:
        loop = MakeClosedLoop(scenario, meshcat=meshcat)
    except (RuntimeError, ValueError) as e:  # Drake refusing the configuration is bad input
        raise ConfigError(f"building the closed loop: {' '.join(str(e).split())}") from None
    simulator = Simulator(loop.diagram)
    simulator.set_target_realtime_rate(realtime_rate)
    context = simulator.get_mutable_context()
    loop.SeedContext(context)
    plant_state = loop.hexarotor.GetOutputPort("state")
    hexarotor_context = loop.hexarotor.GetMyContextFromRoot(context)
    end = loop.end_time()
    if record is not None:
        loop.visualizers[0].StartRecording(False)
    bar = None
    try:
        if progress:
            from tqdm import tqdm

            bar = tqdm(total=round(end, 3), unit="sim s", desc=scenario.name, bar_format=(
                "{l_bar}{bar}| {n:.1f}/{total:.1f} sim s [{elapsed}<{remaining}]"))
        diverged = None
        wall_start = time.perf_counter()
        try:
            simulator.Initialize()
        except RuntimeError as e:
            raise ConfigError(
                f"initialising the simulator: {' '.join(str(e).split())}") from None
        while context.get_time() < end - 1e-9 and diverged is None:
            target = min(context.get_time() + CHECK_INTERVAL, end)
            try:
                simulator.AdvanceTo(target)
            except RuntimeError as e:
                diverged = SimulationDiverged(context.get_time(), f"Drake stopped: {e}")
                break
            reason = divergence(plant_state.Eval(hexarotor_context))
            if reason is not None:
                diverged = SimulationDiverged(context.get_time(), reason)
            if bar is not None:
                bar.update(target - bar.n)
    except KeyboardInterrupt:
        raise SimulationInterrupted(context.get_time()) from None
    finally:
        if bar is not None:
            bar.close()
    wall_time = time.perf_counter() - wall_start
    series = collect_series(loop, context)
    separator = loop.subsystem("separator")
    separator_state = separator.state(separator.GetMyContextFromRoot(context))
    methods, estimates = {}, {}
    if replay_methods and np.any(series["phase"] == INTERACTION):
        methods, estimates = _compare_methods(scenario, series)
    summary = summarize(
        scenario, series, separator_state=separator_state, wall_time=wall_time,
        simulated=context.get_time(), diverged=diverged, replay_methods=replay_methods,
        methods=methods,
    )
    result = RunResult(scenario, series, summary, loop=loop, separator_state=separator_state,
                       estimates=estimates)
    recording = None
    if record is not None:
        loop.visualizers[0].StopRecording()
        loop.visualizers[0].PublishRecording()
        recording = meshcat.StaticHtml()
    if out_dir is None:
        if record is not None:
            write_text(Path(record), recording)
            result.files.append(Path(record))
    else:
        out = Path(out_dir)
        record = None if record is None else Path(record)
        inside = record is not None and _inside(record, out)
        if record is not None and not inside:
            write_text(record, recording)
        # The run's files go into a temporary folder beside ``out`` and are moved in at the
        # end, the old summary removed first: ``out`` always holds one whole run (or, after
        # Ctrl-C, SIGTERM or an I/O error here, the earlier one), never a mix.
        with staged_dir(out) as tmp:
            written = []
            if inside:
                relative = Path(os.path.relpath(os.path.abspath(record), os.path.abspath(out)))
                write_text(tmp / relative, recording)
                written.append(relative)
            write_series(tmp / "timeseries.csv", series)
            written.append(Path("timeseries.csv"))
            if plots:
                from hexsep.plots import PlotRun

                written.extend(p.relative_to(tmp) for p in PlotRun(result, tmp))
            names = [str(p) for p in written]
            summary["files"] = names + ["summary.json"]
            if record is not None and not inside:
                summary["files"].insert(0, str(record))
            summary["file_sizes"] = file_sizes(tmp, names)
            write_summary(tmp / "summary.json", summary)
        if record is not None and not inside:
            result.files.append(record)
        result.files.extend(out / name for name in names)
        result.files.append(out / "summary.json")
    if diverged is not None:
        diverged.result = result
        raise diverged
    return result
