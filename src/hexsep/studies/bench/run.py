"""Simulation-speed benchmark of the closed loop (``hexsep bench``, ``scripts/bench.py``).

Measures, in one run on one machine, and prints and writes ``bench.json``:

- the real-time factor (simulated s / wall s) of the default scenario, full loop, in a fresh
  process (which also gives the peak resident memory of one run);
- the wall time per hexsep Python block (calls, microseconds per call, share), against the
  rest (Drake's plant, geometry, contact solver, framework), from one instrumented run;
- the floor: the same plant and wall flown through the same manoeuvre by Drake C++
  primitives only (:func:`hexsep.diagram.MakeFloorLoop`), and the ratio full / floor, by
  wall and by CPU time (the machine's load moves the CPU time less);
- the separation core's fit time on the run's own samples;
- sweep throughput with 1 and 2 worker processes, and the speed-up;
- the default plant next to today's former default, TAMSI at 2 ms (where the installed Drake
  still has TAMSI): real-time factors in fresh processes, taken alternately, in the same run;
- with ``--baseline REF``: the benchmark's wall time (``hexsep compare``, default set, one
  seed) with REF's code and with this one, alternately.

No thresholds are asserted; the targets (:data:`TARGETS`) are printed next to the figures.
:func:`collect` measures and returns the figures; :func:`run_bench` also writes bench.json;
:func:`hexsep.studies.bench.report.render` makes the text.
"""

from __future__ import annotations

import json
import multiprocessing
import os
import platform
import resource
import statistics
import tempfile
import time
from pathlib import Path

import numpy as np

from hexsep.results import write_text
from hexsep.studies.bench.profile import BlockProfile, InstrumentLeafSystems

DEFAULT_SCENARIO = "wind_45"
SWEEP_SCENARIOS = ["wind_0", "wind_45", "wind_90", "no_disturbance"]
SWEEP_DURATION = None  # whole trajectory per sweep run (67 s), as `hexsep sweep` runs them
QUICK_DURATION = 4.0  # [s] --quick: a smoke test of every measurement, not a figure
QUICK_SWEEP_DURATION = 1.0  # [s]
MAX_FIT_REPEATS = 1000  # [-] most repeats of the timed separation fit
TARGETS = {  # on a 2-core machine
    "real_time_factor_min": 10.0,
    "full_over_floor_max": 2.5,
    "sweep_speedup_2_workers_min": 1.8,
    "peak_rss_mib_max": 1024.0,
    "airspeed_over_thesis_max": 1.15,  # the airspeed model at most 15 % slower than the thesis's
    "default_over_tamsi_rtf_min": 1.0,  # the default plant against TAMSI (Drake <= 1.51)
    "benchmark_over_baseline_max": 0.6,  # hexsep compare's wall time against --baseline's
}
AIRSPEED_SCENARIO = "turbulence_moderate"  # timed next to DEFAULT_SCENARIO
AERO_BLOCKS = ("wind", "wind_velocity", "power_sensor")  # the airspeed model's Python blocks
# The former default plant: 2 ms with TAMSI, controller, observer, rotors at 500 Hz.
TAMSI_REFERENCE = ("{plant: {time_step: 0.002, discrete_contact_approximation: tamsi}, "
                   "controller: {period: 0.002}}",)


def run_floor(scenario, end: float, cpu: list | None = None) -> float:
    """Wall time [s] of simulating the floor to ``end`` (its CPU time appended to ``cpu``)."""
    from hexsep.diagram import FloorSimulator

    simulator, _, _ = FloorSimulator(scenario)
    start, cpu_start = time.perf_counter(), time.process_time()
    simulator.AdvanceTo(end)
    if cpu is not None:
        cpu.append(time.process_time() - cpu_start)
    return time.perf_counter() - start


def run_full(scenario, end: float, cpu: list | None = None) -> float:
    """Wall time [s] of simulating the full closed loop to ``end`` (bare ``AdvanceTo``; its
    CPU time appended to ``cpu``)."""
    from pydrake.systems.analysis import Simulator

    from hexsep.diagram import MakeClosedLoop

    loop = MakeClosedLoop(scenario)
    simulator = Simulator(loop.diagram)
    loop.SeedContext(simulator.get_mutable_context())
    simulator.Initialize()
    start, cpu_start = time.perf_counter(), time.process_time()
    simulator.AdvanceTo(end)
    if cpu is not None:
        cpu.append(time.process_time() - cpu_start)
    return time.perf_counter() - start


# ----------------------------------------------------------------------------- measurements
def _load(name: str, duration: float | None, overrides: tuple[str, ...] = ()):
    from hexsep.scenario import LoadScenario

    extra = [] if duration is None else [f"{{duration: {duration!r}}}"]
    return LoadScenario(name, overrides=[*overrides, *extra])


def _run_in_fresh_process(name: str, duration: float | None, overrides: tuple[str, ...]) -> dict:
    """One ``Simulate`` (no files) in this process: speed, peak RSS, separator samples."""
    from hexsep.simulate import Simulate

    start, cpu_start = time.perf_counter(), time.process_time()
    result = Simulate(_load(name, duration, overrides), plots=False)
    total, cpu = time.perf_counter() - start, time.process_time() - cpu_start
    state = result.separator_state
    return {
        "simulated_s": result.summary["simulated_time"],
        "loop_wall_s": result.summary["wall_time"],
        "simulate_call_wall_s": total,
        "simulate_call_cpu_s": cpu,
        "cpu_real_time_factor": result.summary["simulated_time"] / cpu,
        "real_time_factor": result.summary["real_time_factor"],
        "peak_rss_mib": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0,
        "F_prio": state.F_prio.tolist(),
        "F_cali": state.F_cali.tolist(),
        "seed": result.scenario.seed,
    }


def measure_default_run(name: str, duration: float | None, overrides: tuple[str, ...] = ()) -> dict:
    """Real-time factor and peak resident memory of one run, in a spawned process."""
    from concurrent.futures import ProcessPoolExecutor

    with ProcessPoolExecutor(1, mp_context=multiprocessing.get_context("spawn")) as pool:
        return pool.submit(_run_in_fresh_process, name, duration, overrides).result()


def measure_configurations(
    name: str, duration: float | None, configurations: dict[str, tuple[str, ...]],
    repeats: int = 2,
) -> dict:
    """Real-time factor of each configuration (overrides), fresh processes, taken alternately.

    Returns {label: {overrides, real_time_factor (best), samples}}; the machine's load moves
    every sample alike, so the labels compare within one call.
    """
    samples: dict[str, list[float]] = {label: [] for label in configurations}
    cpu: dict[str, list[float]] = {label: [] for label in configurations}
    for _ in range(repeats):
        for label, overrides in configurations.items():
            run = measure_default_run(name, duration, overrides)
            samples[label].append(run["real_time_factor"])
            cpu[label].append(run["cpu_real_time_factor"])
    return {label: {"overrides": list(configurations[label]),
                    "real_time_factor": max(values), "samples": values,
                    "cpu_real_time_factor": max(cpu[label]), "cpu_samples": cpu[label]}
            for label, values in samples.items()}


def measure_profile(
    name: str, duration: float | None, repeats: int = 2, overrides: tuple[str, ...] = ()
) -> dict:
    """Full loop and floor, alternately ``repeats`` times (best of), then one instrumented run.

    The full loop here is a bare ``Simulator.AdvanceTo`` (no divergence checks, no result
    processing), as the floor is, so that full / floor compares like with like.
    """
    from pydrake.systems.analysis import Simulator

    from hexsep.diagram import MakeClosedLoop

    scenario = _load(name, duration, overrides)
    end = MakeClosedLoop(scenario).end_time()
    full, floor, full_cpu, floor_cpu = [], [], [], []
    for _ in range(repeats):
        full.append(run_full(scenario, end, full_cpu))
        floor.append(run_floor(scenario, end, floor_cpu))
    full_s, floor_s = min(full), min(floor)
    profile = BlockProfile()
    with InstrumentLeafSystems(profile):
        loop = MakeClosedLoop(scenario)
    simulator = Simulator(loop.diagram)
    simulator.Initialize()
    start = time.perf_counter()
    simulator.AdvanceTo(end)
    instrumented_s = time.perf_counter() - start
    blocks = profile.per_block()
    python_s = sum(b["seconds"] for b in blocks.values())
    for b in blocks.values():
        b["percent"] = 100.0 * b["seconds"] / instrumented_s
        b["us_per_sim_s"] = 1e6 * b["seconds"] / end
    return {
        "simulated_s": end,
        "repeats": repeats,
        "full_wall_s": full_s,
        "full_wall_samples_s": full,
        "floor_wall_s": floor_s,
        "floor_wall_samples_s": floor,
        "full_over_floor": full_s / floor_s,
        "full_cpu_s": min(full_cpu),
        "floor_cpu_s": min(floor_cpu),
        "full_over_floor_cpu": min(full_cpu) / min(floor_cpu),
        "excess_over_floor_s": full_s - floor_s,
        "floor_real_time_factor": end / floor_s,
        "full_bare_real_time_factor": end / full_s,
        "instrumented_wall_s": instrumented_s,
        "python_s": python_s,
        "python_percent": 100.0 * python_s / instrumented_s,
        "rest_s": instrumented_s - python_s,
        "rest_percent": 100.0 * (instrumented_s - python_s) / instrumented_s,
        "steps": round(end / scenario.controller.period),
        "per_step_us": {  # per controller period, the rate of every per-step Python call
            "full": 1e6 * full_s * scenario.controller.period / end,
            "floor": 1e6 * floor_s * scenario.controller.period / end,
            "hexsep_python": 1e6 * python_s * scenario.controller.period / end,
            "other_excess": 1e6 * (full_s - floor_s - python_s) * scenario.controller.period / end,
        },
        "blocks": dict(sorted(blocks.items(), key=lambda kv: -kv[1]["seconds"])),
    }


def interleaved_walls(scenarios: dict, end: float, slice_s: float = 1.0) -> dict[str, float]:
    """Wall time [s] of each scenario's bare ``AdvanceTo(end)``, run side by side in this
    process in ``slice_s`` slices, the order reversed every slice (so a change of the
    machine's load falls on all of them alike)."""
    from pydrake.systems.analysis import Simulator

    from hexsep.diagram import MakeClosedLoop

    simulators = {}
    for name, scenario in scenarios.items():
        loop = MakeClosedLoop(scenario)
        simulator = Simulator(loop.diagram)
        loop.SeedContext(simulator.get_mutable_context())
        simulator.Initialize()
        simulators[name] = (loop, simulator)
    walls = dict.fromkeys(scenarios, 0.0)
    order = list(scenarios)
    t = 0.0
    while t < end - 1e-9:
        t = min(t + slice_s, end)
        for name in order:
            start = time.perf_counter()
            simulators[name][1].AdvanceTo(t)
            walls[name] += time.perf_counter() - start
        order.reverse()
    return walls


def measure_wind_models(duration: float | None, repeats: int = 2) -> dict:
    """Real-time factors of DEFAULT_SCENARIO (thesis wind) and AIRSPEED_SCENARIO (airspeed
    model, Dryden turbulence), side by side in this process (:func:`interleaved_walls`, best
    of ``repeats``, bare ``AdvanceTo``), and the airspeed model's Python blocks per step from
    an instrumented run."""
    from pydrake.systems.analysis import Simulator

    from hexsep.diagram import MakeClosedLoop

    thesis = _load(DEFAULT_SCENARIO, duration)
    airspeed = _load(AIRSPEED_SCENARIO, duration)
    end = MakeClosedLoop(thesis).end_time()
    walls = {DEFAULT_SCENARIO: [], AIRSPEED_SCENARIO: []}
    for _ in range(repeats):
        for name, wall in interleaved_walls({DEFAULT_SCENARIO: thesis,
                                             AIRSPEED_SCENARIO: airspeed}, end).items():
            walls[name].append(wall)
    profile = BlockProfile()
    with InstrumentLeafSystems(profile):
        loop = MakeClosedLoop(airspeed)
    simulator = Simulator(loop.diagram)
    loop.SeedContext(simulator.get_mutable_context())
    simulator.Initialize()
    start = time.perf_counter()
    simulator.AdvanceTo(end)
    instrumented_s = time.perf_counter() - start
    blocks = profile.per_block()
    steps = round(end / airspeed.controller.period)
    aero = {name: {"us_per_step": 1e6 * blocks[name]["seconds"] / steps,
                   "percent": 100.0 * blocks[name]["seconds"] / instrumented_s}
            for name in AERO_BLOCKS if name in blocks}
    best = {name: min(w) for name, w in walls.items()}
    return {
        "simulated_s": end,
        "repeats": repeats,
        "wall_samples_s": walls,
        "real_time_factor": {name: end / w for name, w in best.items()},
        "airspeed_over_thesis": best[AIRSPEED_SCENARIO] / best[DEFAULT_SCENARIO],
        "instrumented_wall_s": instrumented_s,
        "instrumented_per_step_us": 1e6 * instrumented_s / steps,
        "aero_blocks": aero,
        "aero_us_per_step": sum(b["us_per_step"] for b in aero.values()),
        "aero_percent": sum(b["percent"] for b in aero.values()),
    }


def measure_fit(F_prio: np.ndarray, F_cali: np.ndarray, seed: int, repeats: int) -> dict:
    """Median wall time of the thesis separation fit on the run's own samples."""
    from hexsep.separation import ThesisSeparator

    times = []
    for _ in range(repeats):
        separator = ThesisSeparator(seed=seed)
        start = time.perf_counter()
        separator.fit(F_prio, F_cali)
        times.append(time.perf_counter() - start)
    return {"samples_prio": len(F_prio), "samples_cali": len(F_cali), "repeats": repeats,
            "median_ms": 1e3 * statistics.median(times), "min_ms": 1e3 * min(times)}


def _sweep_once(names: list[str], jobs: int, duration: float | None) -> float:
    """Wall time [s] of :func:`hexsep.studies.sweep.run.run_sweep` over ``names``, ``jobs``
    workers."""
    from hexsep.studies.sweep.run import run_sweep

    with tempfile.TemporaryDirectory() as out:
        start = time.perf_counter()
        records = run_sweep(names, out, jobs=jobs, force=True, duration=duration,
                            plots=False, report=False)
        wall = time.perf_counter() - start
    failed = [f"{r['name']}: {r['status']} {r.get('error', '')}" for r in records
              if r["status"] != "done"]
    if failed:
        raise RuntimeError(f"sweep runs did not complete: {failed}")
    return wall


def measure_sweep(names: list[str], duration: float | None) -> dict:
    """Throughput (runs per minute) of ``names`` with 1 and with 2 worker processes."""
    one = _sweep_once(names, 1, duration)
    two = _sweep_once(names, 2, duration)
    return {"scenarios": names, "duration_s": duration,
            "runner": "hexsep.studies.sweep.run.run_sweep",
            "wall_1_worker_s": one, "wall_2_workers_s": two,
            "runs_per_min_1_worker": 60.0 * len(names) / one,
            "runs_per_min_2_workers": 60.0 * len(names) / two,
            "speedup_2_workers": one / two}


def machine() -> dict:
    """Where the figures come from."""
    from importlib.metadata import PackageNotFoundError, version

    from hexsep.validation import contact_approximations

    try:
        drake = version("drake")
    except PackageNotFoundError:
        drake = ""
    model = ""
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                model = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return {"cpu": model, "cores": os.cpu_count(), "python": platform.python_version(),
            "drake": drake, "numpy": np.__version__,
            "contact_approximations": contact_approximations(),
            "platform": platform.platform(),
            "load_average_at_start": list(os.getloadavg())}


def collect(
    *, quick: bool, scenario: str = DEFAULT_SCENARIO, fit_repeats: int = 5,
    overrides: tuple[str, ...] = (), sweep: bool = True, compare: bool = True,
    baseline: str | None = None,
) -> dict:
    """All the figures of one benchmark run (see the module docstring).

    ``baseline`` (a git ref of this checkout, or a checkout's folder) adds the benchmark's
    wall time, ``hexsep compare`` with its default set and one seed (``--duration`` of a
    quick run), with that code and with this one, alternately
    (:mod:`hexsep.studies.bench.versions`).

    ``overrides`` (YAML snippets) apply to the timed scenario and the floor, not to the sweep,
    which runs the scenarios as ``hexsep sweep`` does. ``compare`` times the default plant
    against :data:`TAMSI_REFERENCE` when this Drake has TAMSI and no overrides are given.
    """
    from hexsep.validation import has_tamsi

    duration = QUICK_DURATION if quick else None
    sweep_names = SWEEP_SCENARIOS[:2] if quick else SWEEP_SCENARIOS
    sweep_duration = QUICK_SWEEP_DURATION if quick else SWEEP_DURATION
    info = machine()
    run = measure_default_run(scenario, duration, overrides)
    F_prio, F_cali = np.array(run.pop("F_prio")), np.array(run.pop("F_cali"))
    profile = measure_profile(scenario, duration, repeats=1 if quick else 2,
                              overrides=overrides)
    if len(F_prio) >= 2 and len(F_cali) >= 10:
        fit = measure_fit(F_prio, F_cali, run["seed"], fit_repeats)
    else:  # a quick run may stop before calibration ends: fit synthetic-length samples
        rng = np.random.default_rng(0)
        fit = measure_fit(rng.standard_normal((200, 3)), rng.standard_normal((300, 3)), 0,
                          fit_repeats)
        fit["synthetic"] = True
    sweep = measure_sweep(sweep_names, sweep_duration) if sweep else None
    wind_models = measure_wind_models(duration, repeats=1 if quick else 3)
    configurations = None
    if compare and not overrides and has_tamsi():
        configurations = measure_configurations(
            scenario, duration, {"default": (), "tamsi": TAMSI_REFERENCE},
            repeats=1 if quick else 2)
    versions = None
    if baseline is not None:
        from hexsep.studies.bench.versions import measure_versions, resolve_baseline

        with tempfile.TemporaryDirectory() as tmp:
            versions = measure_versions(
                resolve_baseline(baseline, Path(tmp)),
                **({"scenarios": ["wind_45"], "duration": 40.0} if quick else {}))
        versions["baseline"] = baseline
    scenario_obj = _load(scenario, duration, overrides)
    figures = {
        "scenario": scenario,
        "overrides": list(overrides),
        "quick": quick,
        "machine": info,
        "plant": {"time_step": scenario_obj.plant.time_step,
                  "discrete_contact_approximation":
                      scenario_obj.plant.discrete_contact_approximation,
                  "contact_surface_representation":
                      scenario_obj.plant.contact_surface_representation,
                  "controller_period": scenario_obj.controller.period},
        "run": run,
        "profile": profile,
        "fit": fit,
        "sweep": sweep,
        "wind_models": wind_models,
        "configurations": configurations,
        "versions": versions,
        "targets": TARGETS,
    }
    figures["met"] = {
        "real_time_factor": run["real_time_factor"] >= TARGETS["real_time_factor_min"],
        "full_over_floor": profile["full_over_floor"] <= TARGETS["full_over_floor_max"],
        "sweep_speedup": None if sweep is None
        else sweep["speedup_2_workers"] >= TARGETS["sweep_speedup_2_workers_min"],
        "peak_rss": run["peak_rss_mib"] < TARGETS["peak_rss_mib_max"],
        "airspeed_over_thesis": wind_models["airspeed_over_thesis"]
        <= TARGETS["airspeed_over_thesis_max"],
        "default_over_tamsi_rtf": None if configurations is None
        else configurations["default"]["real_time_factor"]
        >= configurations["tamsi"]["real_time_factor"]
        * TARGETS["default_over_tamsi_rtf_min"],
        "benchmark_over_baseline": None if versions is None
        else versions["current_over_baseline"] <= TARGETS["benchmark_over_baseline_max"],
    }
    return figures


def run_bench(out: str | Path = "bench.json", **options) -> dict:
    """:func:`collect` (``options`` are its keywords), written to ``out`` as JSON; returns it."""
    figures = collect(**options)
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    write_text(out, json.dumps(figures, indent=2) + "\n")
    return figures
