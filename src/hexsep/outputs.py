"""Output folders that are always one whole result or none, and never a user's files lost.

Every command checks its output paths before anything runs (:func:`check_output_dir`,
:func:`check_output_file`, :func:`check_new_path`): writable, a folder where a folder is
needed, not the input, and not a folder holding files hexsep did not write. A result is
written into a temporary folder beside its target (:func:`staged_dir`) and moved in at the
end: the old ``summary.json`` (the mark of a finished result) is removed first, the files the
old result listed are moved out, the new files moved in, ``summary.json`` last. Files hexsep
did not write are never touched. :func:`output_lock` keeps a second writer off a folder.

A folder is hexsep's only by the marker :data:`MARKER` hexsep writes into every folder it
makes, or (an older hexsep's folder) by a summary or study file with hexsep's own keys: a
``"files"`` list alone is not enough. The names of locks and temporary folders
(:func:`side_name`) never push a valid name over the file system's limit.

Drake-free: the log tools use it too.
"""

from __future__ import annotations

import contextlib
import errno
import json
import os
import shutil
import tempfile
from pathlib import Path

from hexsep.errors import ConfigError

MARKER = ".hexsep"
"""An empty file hexsep puts into every output folder it creates: the folder is hexsep's."""

SUMMARY = "summary.json"

STUDY_FILES = {"compare.json": ("records", "methods", "ranking"),
               "force_compare.json": ("rows", "failures", "targets", "runs"),
               "experiments.json": ("experiments", "effects", "seeds")}
"""What a study writes at the top of its folder, and the keys its content always has."""

SWEEP_FILE = "sweep.json"
"""The sweep's list of records, each with these keys."""
SWEEP_KEYS = ("name", "status", "out_dir")

SUMMARY_KEYS = (("scenario", "scenario_hash", "simulated_time", "separation_phases", "files"),
                ("log", "format", "phases", "signals", "methods", "options", "files"))
"""The keys of a run's summary (``hexsep simulate``) and of a log's (``hexsep separate``):
a summary.json with one of these sets whole is hexsep's."""

DEFAULT_NAME_MAX = 255
"""[characters] the longest file name, when the file system does not say."""


def _resolved(path: Path) -> Path:
    return Path(os.path.abspath(Path(path).expanduser()))


def _existing_ancestor(path: Path) -> Path:
    path = _resolved(path)
    while not path.exists() and path != path.parent:
        path = path.parent
    return path


def name_max(folder: Path) -> int:
    """The longest file name [characters] the file system of ``folder`` takes."""
    try:
        return int(os.pathconf(_existing_ancestor(folder), "PC_NAME_MAX"))
    except (OSError, ValueError):
        return DEFAULT_NAME_MAX


def side_name(target: Path, suffix: str) -> str:
    """The name of a hidden entry beside ``target`` (``.<name><suffix>``: a lock, a temporary
    folder's prefix), shortened with a hash of the full name when it would not fit the file
    system (``extra`` characters are kept free for mkdtemp's random tail)."""
    import hashlib

    target = _resolved(target)
    extra = 8 if suffix.endswith("-") else 0  # mkdtemp's random characters
    name = f".{target.name}{suffix}"
    limit = name_max(target.parent)
    if len(name.encode()) + extra <= limit:
        return name
    digest = hashlib.sha256(target.name.encode()).hexdigest()[:10]
    keep = limit - extra - len(suffix) - len(digest) - 2
    head = target.name.encode()[:max(keep, 1)].decode(errors="ignore")
    return f".{head}~{digest}{suffix}"


def _check_names(path: Path, what: str) -> None:
    limit = name_max(Path(path).parent)
    for part in _resolved(path).parts:
        if len(part.encode()) > limit:
            raise ConfigError(f"{what} {path}: the name {part[:40]}... has {len(part.encode())} "
                              f"characters, more than the {limit} the file system allows; "
                              "choose a shorter name")


def _check_writable(path: Path, what: str) -> None:
    _check_names(path, what)
    ancestor = _existing_ancestor(path)
    if not ancestor.is_dir():
        raise ConfigError(f"{what} {path}: {ancestor} is a file, not a folder; choose a path "
                          "under a folder")
    if not os.access(ancestor, os.W_OK | os.X_OK):
        raise ConfigError(f"{what} {path}: {ancestor} is not writable; choose a writable path")


def _overlaps(a: Path, b: Path) -> bool:
    a, b = _resolved(a), _resolved(b)
    return a == b or a in b.parents or b in a.parents


def _ours(entry: Path) -> bool:
    """A lock or temporary entry hexsep leaves beside its outputs, or a run folder of its own
    (marked, or holding a hexsep summary)."""
    name = entry.name
    if name.startswith(".") and (name.endswith(".lock") or ".tmp-" in name or ".old-" in name):
        return True
    if not entry.is_dir() or entry.is_symlink():
        return False
    try:
        names = [p.name for p in entry.iterdir()]
    except OSError:
        return False
    return MARKER in names or (SUMMARY in names and _summary_ok(entry / SUMMARY))


def _json(path: Path):
    try:
        return json.loads(Path(path).read_text())
    except (OSError, ValueError):
        return None


def _summary_ok(path: Path) -> bool:
    """A summary.json hexsep wrote: one of :data:`SUMMARY_KEYS` whole, a ``files`` list."""
    summary = _json(path)
    return (isinstance(summary, dict) and isinstance(summary.get("files"), list)
            and any(all(k in summary for k in keys) for keys in SUMMARY_KEYS))


def _study_ok(path: Path) -> bool:
    """A study file hexsep wrote (:data:`STUDY_FILES`, :data:`SWEEP_FILE`)."""
    content = _json(path)
    if path.name == SWEEP_FILE:
        return (isinstance(content, list) and all(
            isinstance(r, dict) and all(k in r for k in SWEEP_KEYS) for r in content))
    keys = STUDY_FILES.get(path.name, ())
    return isinstance(content, dict) and bool(keys) and all(k in content for k in keys)


def is_hexsep_folder(path: Path) -> bool:
    """An empty folder, or one hexsep marked, or (an older hexsep's, no marker yet) one holding
    a summary or study file with hexsep's own keys; never one whose only claim is a
    ``"files"`` list."""
    path = Path(path)
    try:
        entries = [p.name for p in path.iterdir()]
    except OSError:
        return False
    if not entries or MARKER in entries:
        return True
    if all(_ours(path / name) for name in entries):  # a study's run folders, its locks
        return True
    for study in (*STUDY_FILES, SWEEP_FILE):
        if study in entries and _study_ok(path / study):
            return True
    return SUMMARY in entries and _summary_ok(path / SUMMARY)


def claim_dir(path) -> Path:
    """Makes the (checked) output folder ``path`` and marks it hexsep's (:data:`MARKER`)."""
    path = Path(path)
    path.mkdir(parents=True, exist_ok=True)
    marker = path / MARKER
    if not marker.exists():
        write_marker(marker)
    return path


@contextlib.contextmanager
def claimed_dir(path):
    """:func:`claim_dir` for the time of the block; when the block raises before anything
    but the marker went into the folder (a study refused), the marker it wrote is removed
    again, and the folder too if it made it: a refusal leaves the folder as it found it."""
    path = Path(path)
    existed = path.exists()
    had_marker = (path / MARKER).exists()
    claim_dir(path)
    try:
        yield path
    except BaseException:
        with contextlib.suppress(OSError):
            if not had_marker and [p.name for p in path.iterdir()] == [MARKER]:
                (path / MARKER).unlink()
                if not existed:
                    path.rmdir()
        raise


def write_marker(marker: Path) -> None:
    import hexsep

    Path(marker).write_text(f"hexsep {hexsep.__version__}\n")


def check_output_dir(path, what: str, *, inputs=(), foreign_ok: bool = False) -> Path:
    """ConfigError unless ``path`` can take a hexsep result folder (see module)."""
    path = Path(path)
    _check_names(path, what)
    for source in inputs:
        if source is not None and _overlaps(path, source):
            raise ConfigError(f"{what} {path}: it is, holds or lies inside the input {source}; "
                              "choose another output folder")
    if path.exists() and not path.is_dir():
        raise ConfigError(f"{what} {path}: a file is there, a folder is needed; choose "
                          "another path")
    if path.is_dir():
        if not os.access(path, os.W_OK | os.X_OK):
            raise ConfigError(f"{what} {path}: the folder is not writable; choose a "
                              "writable path")
        if not foreign_ok and not is_hexsep_folder(path):
            raise ConfigError(f"{what} {path}: the folder holds files hexsep did not write; "
                              "choose an empty or new folder (nothing is deleted)")
    _check_writable(path, what)
    return path


def check_output_file(path, what: str, *, inputs=()) -> Path:
    """ConfigError unless ``path`` can take a file (not a folder, writable, not an input)."""
    path = Path(path)
    _check_names(path, what)
    for source in inputs:
        if source is not None and _overlaps(path, source):
            raise ConfigError(f"{what} {path}: it is or lies inside the input {source}; "
                              "choose another path")
    if path.is_dir():
        raise ConfigError(f"{what} {path}: a folder is there, a file is needed; choose a "
                          "file name")
    if path.exists() and not os.access(path, os.W_OK):
        raise ConfigError(f"{what} {path}: the file is not writable")
    _check_writable(path, what)
    return path


def check_new_path(path, what: str, *, others=()) -> Path:
    """ConfigError unless ``path`` does not exist, can be created and is apart from ``others``
    (``(name, path)`` of the other outputs and inputs)."""
    path = Path(path)
    _check_names(path, what)
    if path.exists():
        raise ConfigError(f"{what} {path} exists already; choose a new path")
    for name, other in others:
        if other is not None and _overlaps(path, other):
            raise ConfigError(f"{what} {path}: the same as or inside {name} {other}; choose a "
                              "path apart from it")
    _check_writable(path, what)
    return path


@contextlib.contextmanager
def output_lock(target):
    """An exclusive lock of the output ``target`` (a file ``.<name>.lock`` beside it) for the
    time of the block; ConfigError if another hexsep holds it."""
    import fcntl

    target = _resolved(target)
    target.parent.mkdir(parents=True, exist_ok=True)
    lock = target.parent / side_name(target, ".lock")
    fd = os.open(lock, os.O_RDWR | os.O_CREAT, 0o644)
    try:
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError as e:
            if e.errno in (errno.EAGAIN, errno.EACCES):
                raise ConfigError(f"output {target}: another hexsep is writing to it (lock "
                                  f"{lock}); wait for it or choose another folder") from None
            raise
        os.write(fd, f"{os.getpid()}\n".encode())
        try:
            yield lock
        finally:
            with contextlib.suppress(OSError):
                os.unlink(lock)
    finally:
        os.close(fd)


def _old_files(out: Path) -> list[str]:
    """The files the result in ``out`` lists in its summary (its own), summary excluded."""
    try:
        summary = json.loads((out / SUMMARY).read_text())
    except (OSError, ValueError):
        return []
    files = summary.get("files") if isinstance(summary, dict) else None
    if not isinstance(files, list):
        return []
    return [f for f in files if isinstance(f, str) and f != SUMMARY
            and not Path(f).is_absolute() and ".." not in Path(f).parts]


def commit_dir(tmp: Path, out: Path) -> None:
    """Moves the result in ``tmp`` into ``out`` (see module); removes ``tmp``."""
    tmp, out = Path(tmp), Path(out)
    if not out.exists():
        tmp.chmod(0o755)  # mkdtemp makes 0700; results are meant to be shared
        os.rename(tmp, out)
        return
    old = _old_files(out)
    (out / SUMMARY).unlink(missing_ok=True)  # from here the folder is not a finished result
    trash = Path(tempfile.mkdtemp(dir=out.parent, prefix=side_name(out, ".old-")))
    try:
        for name in old:
            source = out / name
            if source.is_file() or source.is_dir():
                destination = trash / name
                destination.parent.mkdir(parents=True, exist_ok=True)
                os.rename(source, destination)
        entries = sorted(tmp.iterdir(), key=lambda p: p.name == SUMMARY)  # summary last
        for source in entries:
            target = out / source.name
            if target.is_dir() and not target.is_symlink():
                replaced = trash / "replaced"
                replaced.mkdir(exist_ok=True)
                os.rename(target, replaced / source.name)
            os.replace(source, target)
    finally:
        shutil.rmtree(trash, ignore_errors=True)
        shutil.rmtree(tmp, ignore_errors=True)


CAUSES = {errno.ENOSPC: "the disk is full; free some space or write elsewhere",
          errno.EDQUOT: "the disk quota is used up; free some space or write elsewhere",
          errno.ENAMETOOLONG: "a name is longer than the file system allows; choose a "
                              "shorter one",
          errno.EACCES: "permission denied; choose a path you may write",
          errno.EPERM: "not permitted; choose a path you may write",
          errno.EROFS: "a read-only file system; choose a writable path"}


def describe_os_error(error: OSError) -> str:
    """One line naming the path and the cause of an I/O error (and that nothing earlier was
    lost: every output is staged, see module)."""
    cause = error.strerror or str(error) or type(error).__name__
    name = errno.errorcode.get(error.errno or 0)
    hint = CAUSES.get(error.errno or 0)
    head = (cause if error.filename is None else f"{error.filename}: {cause}") + (
        f" ({name})" if name else "")
    tail = f"; {hint}" if hint else ""
    if error.filename is None:
        return f"{head}{tail}"
    return f"{head}{tail}; nothing half-written was left and earlier results are as they were"


@contextlib.contextmanager
def naming_path(path, staging=None):
    """Gives an OSError raised in the block the output's own path: ``path`` when it names
    none (a writer's ENOSPC), the path in ``path`` when it names one in the ``staging``
    folder that stands for it (the user never chose that name)."""
    try:
        yield
    except OSError as e:
        name = None if e.filename is None else str(e.filename)
        if name is None:
            raise OSError(e.errno, e.strerror or str(e), str(path)) from e
        if staging is not None and (name == str(staging) or name.startswith(f"{staging}/")):
            raise OSError(e.errno, e.strerror or str(e),
                          str(path) + name[len(str(staging)):]) from e
        raise


@contextlib.contextmanager
def staged_dir(out):
    """A temporary folder beside ``out`` for a result; moved into ``out`` when the block ends
    normally, removed when it raises (Ctrl-C, SIGTERM, an I/O error): ``out`` keeps its
    earlier result whole."""
    out = _resolved(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(dir=out.parent, prefix=side_name(out, ".tmp-")))
    try:
        with naming_path(out, tmp):
            write_marker(tmp / MARKER)
            yield tmp
            commit_dir(tmp, out)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise


@contextlib.contextmanager
def staged_entry(target):
    """A path with ``target``'s own name inside a temporary folder beside it (so a bag's data
    file takes its final name); renamed to ``target`` when the block ends normally, removed
    when it raises. ``target`` must not exist."""
    target = _resolved(target)
    target.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(dir=target.parent, prefix=side_name(target, ".tmp-")))
    try:
        with naming_path(target, tmp / target.name):
            yield tmp / target.name
            os.rename(tmp / target.name, target)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


def file_sizes(folder: Path, names) -> dict[str, int]:
    """{name: size in bytes} of the files ``names`` in ``folder`` (folders: total size)."""
    sizes = {}
    for name in names:
        path = Path(folder) / name
        if path.is_dir():
            sizes[name] = sum(p.stat().st_size for p in path.rglob("*") if p.is_file())
        elif path.is_file():
            sizes[name] = path.stat().st_size
    return sizes
