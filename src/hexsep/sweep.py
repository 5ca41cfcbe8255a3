"""``hexsep sweep``: many scenarios in parallel worker processes, locally or on Dask.

Each scenario runs in its own process through :func:`run_scenario`, which never raises: a
scenario that is misconfigured, fails or diverges comes back as a record with its error, and
the sweep goes on with the others. Results go to ``<out>/<scenario>/`` (the files of
``hexsep simulate`` plus the resolved ``scenario.yaml``). A scenario whose complete
``summary.json`` carries the same :func:`run_key` (resolved scenario, hexsep source, output
flags) is not run again unless ``force``. At the end the sweep writes the figures and
``REPORT.md`` (:mod:`hexsep.report`).

Ctrl-C stops the local workers and raises :class:`SweepInterrupted`; finished runs keep
their files and an unfinished one has no ``summary.json``. Local workers ignore SIGINT (the
sweep handles it) and exit by themselves when the sweep process dies, even by SIGKILL.

The Dask path (``executor="dask"``) submits the same function to a ``distributed``
scheduler; the workers must see the output folder (a shared file system) and have hexsep
installed.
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

from hexsep.results import write_summary, write_text

STATUSES = ("done", "skipped", "diverged", "failed")
"""Record status: ran and finished; finished earlier with the same hash; diverged; failed."""


PARENT_POLL = 0.5
"""[s] How often a local worker checks that the sweep process that started it is alive."""


class SweepInterrupted(KeyboardInterrupt):
    """Ctrl-C stopped the sweep; ``done`` of ``total`` scenarios had finished."""

    def __init__(self, done: int, total: int):
        super().__init__(f"interrupted: {done} of {total} scenarios done")
        self.done = done
        self.total = total


@functools.lru_cache(maxsize=1)
def source_hash() -> str:
    """SHA-256 of hexsep's version and of every ``.py`` file of the installed package."""
    import hexsep

    digest = hashlib.sha256(hexsep.__version__.encode())
    root = Path(hexsep.__file__).parent
    for path in sorted(root.rglob("*.py")):
        digest.update(str(path.relative_to(root)).encode())
        digest.update(path.read_bytes())
    return digest.hexdigest()


def run_key(scenario_hash: str, *, plots: bool) -> str:
    """The sweep's skip key: the resolved scenario, the package source, the output flags.

    Two runs with equal keys write the same files; a change of any of the three (a
    scenario field, any line of hexsep, ``--no-plots``) gives another key, so the run is
    redone rather than reused.
    """
    text = json.dumps({"scenario": scenario_hash, "source": source_hash(), "plots": plots})
    return hashlib.sha256(text.encode()).hexdigest()


def finished_key(run_dir: Path) -> str | None:
    """The ``run_key`` of the complete run in ``run_dir``, None if it is not complete.

    Complete means: ``summary.json`` (written last, atomically) parses, carries the key
    the sweep added after the run, and every file it lists exists.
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
    return summary["run_key"]


def _watch_parent(parent: int) -> None:
    """Ends this worker process when ``parent`` (the sweep) is gone, e.g. SIGKILLed."""
    while True:
        if os.getppid() != parent:
            os._exit(1)
        time.sleep(PARENT_POLL)


def _worker_init(parent: int) -> None:
    """Initialiser of a local worker: Ctrl-C is the sweep's to handle; die with the sweep."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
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
) -> dict:
    """Runs scenario ``name`` into ``out_root/name`` unless done; returns its record.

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
        key = run_key(ScenarioHash(scenario), plots=plots)
        if not force and finished_key(out) == key:
            record["status"] = "skipped"
        else:
            # summary.json marks a finished run: remove it first, so a run stopped half-way
            # (Ctrl-C, a killed worker) is never taken for a finished one.
            (out / "summary.json").unlink(missing_ok=True)
            write_text(out / "scenario.yaml", DumpScenario(scenario))
            Simulate(scenario, out_dir=out, plots=plots)
            record["status"] = "done"
            _add_key(out, key)
    except SimulationDiverged as e:
        record.update(status="diverged", error=str(e))
        if key is not None and (out / "summary.json").is_file():
            _add_key(out, key)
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


def _local_futures(jobs: int, calls: list[tuple], function: Callable | None = None) -> Iterable:
    # "spawn": a clean interpreter per worker, nothing inherited from the parent's Drake state.
    # ``function`` (default run_scenario) is called as function(*args, **kwargs) per call.
    function = function or run_scenario
    executor = ProcessPoolExecutor(max_workers=jobs,
                                   mp_context=multiprocessing.get_context("spawn"),
                                   initializer=_worker_init, initargs=(os.getpid(),))
    try:
        futures = {executor.submit(function, *args, **kwargs): args[0]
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


def _dask_futures(scheduler: str | None, jobs: int, calls: list[tuple],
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
    from hexsep.params import ConfigError

    if not (isinstance(jobs, int) and jobs >= 1):
        raise ConfigError(f"jobs must be an integer >= 1, got {jobs!r}")
    if executor not in ("local", "dask"):
        raise ConfigError(f"executor must be 'local' or 'dask', got {executor!r}")
    if duration is not None and not duration > 0:
        raise ConfigError(f"duration must be > 0 [s], got {duration}")


def run_sweep(
    names: list[str],
    out_dir: str | Path,
    *,
    jobs: int = 2,
    force: bool = False,
    duration: float | None = None,
    executor: str = "local",
    scheduler: str | None = None,
    plots: bool = True,
    report: bool = True,
    on_record: Callable[[dict], None] | None = None,
) -> list[dict]:
    """Runs ``names`` into ``out_dir``, ``jobs`` at a time; returns one record per name.

    ``duration`` [s] shortens every run (it enters the scenario, so its hash). ``executor``
    is "local" (a process pool) or "dask" (``scheduler`` HOST:PORT, or a loopback
    ``LocalCluster`` of ``jobs`` workers when None). ``on_record`` is called as each run
    finishes. With ``report``, writes the figures and REPORT.md from the run folders.
    """
    from hexsep.params import ConfigError

    if not names:
        raise ConfigError("no scenarios to sweep")
    if len(set(names)) != len(names):
        twice = sorted({n for n in names if names.count(n) > 1})
        raise ConfigError(f"scenarios listed twice: {twice}")
    check_run_options(jobs=jobs, executor=executor, duration=duration)
    overrides = () if duration is None else (f"{{duration: {duration!r}}}",)
    out_dir = Path(out_dir)
    calls = [((name, str(out_dir)), {"force": force, "overrides": overrides, "plots": plots})
             for name in names]
    futures = (_local_futures(jobs, calls) if executor == "local"
               else _dask_futures(scheduler, jobs, calls))
    records = {}
    try:
        for name, future in futures:
            try:
                record = future.result()
            except Exception as e:  # noqa: BLE001 - a lost worker fails its scenario only
                record = {"name": name, "status": "failed", "out_dir": str(out_dir / name),
                          "wall_time": 0.0, "error": f"worker lost: {type(e).__name__}: {e}"}
            records[name] = record
            if on_record is not None:
                on_record(record)
    except KeyboardInterrupt:
        futures.close()  # stops the workers before the message is printed
        raise SweepInterrupted(len(records), len(names)) from None
    ordered = [records[name] for name in names]
    if report:
        from hexsep.report import WriteReport

        WriteReport(out_dir, ordered)
    return ordered


def describe(record: dict) -> str:
    """One line about a finished run, for the sweep's log."""
    head = f"{record['name']}: {record['status']} in {record['wall_time']:.1f} s"
    if record["status"] == "failed":
        return f"{head}: {record['error']}"
    summary = record.get("summary") or {}
    metrics = summary.get("metrics", {})
    raw = metrics.get("rmse_raw", {}).get("total")
    sep = metrics.get("rmse_separated", {}).get("total")
    tail = ""
    if raw is not None and sep is not None:
        tail = f": RMSE raw {raw:.3f} N, separated {sep:.3f} N"
    if record["status"] == "diverged":
        tail += f" ({record['error']})"
    return head + tail
