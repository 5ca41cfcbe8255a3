"""Running scenarios for a study: one run (or its reuse), its skip key, and the executors.

:func:`run_scenario` runs one scenario into its folder and never raises: a scenario that is
misconfigured, fails or diverges comes back as a record with its error. A scenario whose
complete ``summary.json`` carries the same :func:`run_key` (resolved scenario, the source
that makes a run's numbers, output flags) is not run again unless ``force``.
:func:`local_futures` (a process pool of "spawn" workers that die with their parent) and
:func:`dask_futures` (a ``distributed`` scheduler) run many calls; every study uses them.
"""

from __future__ import annotations

import functools
import hashlib
import json
import multiprocessing
import os
import signal
import threading
import time
import traceback
from collections.abc import Callable, Iterable
from concurrent.futures import ProcessPoolExecutor, as_completed
from pathlib import Path

from hexsep.outputs import check_output_dir, output_lock, staged_dir
from hexsep.results import write_summary, write_text

STATUSES = ("done", "skipped", "diverged", "failed")
"""Record status: ran and finished; finished earlier with the same hash; diverged; failed."""


PARENT_POLL = 0.5
"""[s] How often a local worker checks that the sweep process that started it is alive."""


RUN_SOURCES = ("physics", "systems", "separation", "diagram.py", "simulate.py", "scenario.py",
               "params.py", "validation.py", "errors.py", "metrics.py", "results.py",
               "outputs.py")
"""The parts of the package that make a run's numbers and files (the model, the blocks, the
separation, the scenario, the summary's metrics and the file format), relative to it. Reports,
figures, the studies, the log tools and the command line are not among them: rewording a
report reruns nothing."""


@functools.lru_cache(maxsize=1)
def source_hash() -> str:
    """SHA-256 of hexsep's version and of the ``.py`` files of :data:`RUN_SOURCES`."""
    import hexsep

    digest = hashlib.sha256(hexsep.__version__.encode())
    root = Path(hexsep.__file__).parent
    for part in RUN_SOURCES:
        paths = [root / part] if part.endswith(".py") else sorted((root / part).rglob("*.py"))
        for path in paths:
            digest.update(str(path.relative_to(root)).encode())
            digest.update(path.read_bytes())
    return digest.hexdigest()


def run_key(scenario_hash: str, *, plots: bool, methods: bool = True) -> str:
    """The sweep's skip key: the resolved scenario, the package source, the output flags.

    Two runs with equal keys write the same files; a change of any of the three (a
    scenario field, any line of hexsep, ``--no-plots`` or the summary's method replays)
    gives another key, so the run is redone rather than reused.
    """
    text = json.dumps({"scenario": scenario_hash, "source": source_hash(), "plots": plots,
                       "methods": methods})
    return hashlib.sha256(text.encode()).hexdigest()


def finished_key(run_dir: Path) -> str | None:
    """The ``run_key`` of the complete run in ``run_dir``, None if it is not complete.

    Complete means: ``summary.json`` (written last, atomically) parses, carries the key
    the sweep added after the run, and every file it lists exists with the size recorded in
    ``file_sizes`` (a truncated or replaced time series is not a finished run).
    """
    run_dir = Path(run_dir)
    try:
        summary = json.loads((run_dir / "summary.json").read_text())
    except (OSError, ValueError):
        return None
    if not isinstance(summary, dict) or not isinstance(summary.get("run_key"), str):
        return None
    files = summary.get("files")
    if not isinstance(files, list) or not all(
            isinstance(f, str) and (run_dir / f).is_file() for f in files):
        return None
    sizes = summary.get("file_sizes")
    if not isinstance(sizes, dict) or not sizes:
        return None
    for name, size in sizes.items():
        try:
            if (run_dir / name).stat().st_size != size:
                return None
        except OSError:
            return None
    return summary["run_key"]


def _watch_parent(parent: int) -> None:
    """Ends this worker process when ``parent`` (the sweep) is gone, e.g. SIGKILLed."""
    while True:
        if os.getppid() != parent:
            os._exit(1)
        time.sleep(PARENT_POLL)


_terminated = False


UNWIND_TIME = 0.5
"""[s] how long a worker stopped by SIGTERM may unwind (remove its temporary folder and lock)
before it exits regardless, so no run goes on after the sweep stopped it."""


def _on_sigterm(signum, frame) -> None:
    global _terminated
    if _terminated:
        return
    _terminated = True
    timer = threading.Timer(UNWIND_TIME, os._exit, (143,))
    timer.daemon = True
    timer.start()
    raise KeyboardInterrupt


def _call(function: Callable, *args, **kwargs):
    """``function(*args, **kwargs)`` in a worker; after SIGTERM (the sweep stopping it) the
    worker unwinds, so a run's temporary folder and lock are removed, and then exits."""
    try:
        return function(*args, **kwargs)
    except KeyboardInterrupt:
        if _terminated:
            os._exit(143)
        raise


def _worker_init(parent: int) -> None:
    """Initialiser of a local worker: Ctrl-C is the sweep's to handle; die with the sweep;
    SIGTERM unwinds (temporary files removed) before the worker exits."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, _on_sigterm)
    threading.Thread(target=_watch_parent, args=(parent,), daemon=True,
                     name="hexsep-parent-watchdog").start()


def previous_hash(run_dir: Path) -> str | None:
    """The scenario hash of the finished run in ``run_dir``, None if there is none."""
    try:
        summary = json.loads((Path(run_dir) / "summary.json").read_text())
    except (OSError, ValueError):
        return None
    if not (Path(run_dir) / "timeseries.csv").is_file():
        return None
    value = summary.get("scenario_hash") if isinstance(summary, dict) else None
    return value if isinstance(value, str) else None


def run_scenario(
    name: str,
    out_root: str | Path,
    *,
    force: bool = False,
    overrides: tuple[str, ...] = (),
    plots: bool = True,
    methods: bool = True,
) -> dict:
    """Runs scenario ``name`` into ``out_root/name`` unless done; returns its record.

    ``methods`` False: the summary does not replay the methods (the caller does).

    The record is a plain dict: name, status (one of STATUSES), out_dir, wall_time [s],
    error ('' unless failed or diverged) and, when a summary exists, its metrics. Never raises.
    """
    from hexsep.scenario import DumpScenario, LoadScenario, ScenarioHash
    from hexsep.simulate import Simulate, SimulationDiverged

    out = Path(out_root) / name
    record = {"name": name, "status": "failed", "out_dir": str(out), "wall_time": 0.0,
              "error": ""}
    start = time.perf_counter()
    key = None
    try:
        scenario = LoadScenario(name, overrides=list(overrides))
        key = run_key(ScenarioHash(scenario), plots=plots, methods=methods)
        check_output_dir(out, "run folder")
        if not force and finished_key(out) == key:
            record["status"] = "skipped"
        else:
            # Staged as `hexsep simulate` stages its folder: the run (its scenario.yaml too) is
            # written into a temporary folder beside ``out`` and moved in whole at the end, so
            # a run stopped half-way (Ctrl-C, SIGTERM, a killed worker) leaves the earlier
            # run as it was, never a mix of two.
            with output_lock(out), staged_dir(out) as tmp:
                write_text(tmp / "scenario.yaml", DumpScenario(scenario))
                try:
                    Simulate(scenario, out_dir=tmp, plots=plots, replay_methods=methods)
                    record["status"] = "done"
                except SimulationDiverged as e:  # its partial results are kept, keyed
                    record.update(status="diverged", error=str(e))
                if (tmp / "summary.json").is_file():
                    _add_key(tmp, key)
    except Exception as e:  # noqa: BLE001 - a sweep reports every failure and goes on
        record["error"] = f"{type(e).__name__}: {e}"
        record["traceback"] = traceback.format_exc()
    record["wall_time"] = time.perf_counter() - start
    summary = out / "summary.json"
    if record["status"] in ("done", "skipped", "diverged") and summary.is_file():
        record["summary"] = json.loads(summary.read_text())
    return record


def _add_key(run_dir: Path, key: str) -> None:
    """Adds the sweep's ``run_key`` to the run's summary.json (atomically rewritten)."""
    path = Path(run_dir) / "summary.json"
    summary = json.loads(path.read_text())
    summary["run_key"] = key
    write_summary(path, summary)


def local_futures(jobs: int, calls: list[tuple], function: Callable | None = None) -> Iterable:
    # "spawn": a clean interpreter per worker, nothing inherited from the parent's Drake state.
    # ``function`` (default run_scenario) is called as function(*args, **kwargs) per call.
    function = function or run_scenario
    executor = ProcessPoolExecutor(max_workers=jobs,
                                   mp_context=multiprocessing.get_context("spawn"),
                                   initializer=_worker_init, initargs=(os.getpid(),))
    try:
        futures = {executor.submit(_call, function, *args, **kwargs): args[0]
                   for args, kwargs in calls}
        for future in as_completed(futures):
            yield futures[future], future
    except BaseException:  # Ctrl-C or the consumer gone: stop the runs now, do not wait
        _stop_workers(executor)
        raise
    executor.shutdown(wait=True)


def _stop_workers(executor: ProcessPoolExecutor) -> None:
    """Terminates the pool's worker processes and cancels what has not started."""
    processes = list((getattr(executor, "_processes", None) or {}).values())
    executor.shutdown(wait=False, cancel_futures=True)
    for process in processes:
        process.terminate()
    for process in processes:
        process.join(timeout=5)


def dask_futures(scheduler: str | None, jobs: int, calls: list[tuple],
                  function: Callable | None = None) -> Iterable:
    function = function or run_scenario
    try:
        from distributed import Client, LocalCluster
        from distributed import as_completed as dask_as_completed
    except ImportError as e:
        raise RuntimeError(
            "the dask executor needs the 'distributed' package: pip install 'hexsep[dask]'"
        ) from e
    cluster = None
    if scheduler:
        address = scheduler if "://" in scheduler else f"tcp://{scheduler}"
        client = Client(address)
    else:
        cluster = LocalCluster(n_workers=jobs, threads_per_worker=1, processes=True,
                               host="127.0.0.1", dashboard_address=None)
        client = Client(cluster)
    try:
        futures = {client.submit(function, *args, pure=False, **kwargs): args[0]
                   for args, kwargs in calls}
        for future in dask_as_completed(futures):
            yield futures[future], future
    finally:
        client.close()
        if cluster is not None:
            cluster.close()


def check_run_options(*, jobs, executor: str, duration: float | None) -> None:
    """Raises ConfigError naming a bad worker count, executor or run duration [s]."""
    from hexsep.errors import ConfigError

    if not (isinstance(jobs, int) and jobs >= 1):
        raise ConfigError(f"jobs must be an integer >= 1, got {jobs!r}")
    if executor not in ("local", "dask"):
        raise ConfigError(f"executor must be 'local' or 'dask', got {executor!r}")
    from hexsep.validation import MAX_DURATION

    if duration is not None and not 0 < duration <= MAX_DURATION:
        raise ConfigError(f"duration must be > 0 and at most {MAX_DURATION:g} [s], "
                          f"got {duration}")
