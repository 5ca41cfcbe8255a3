"""The streaming estimator interface every separation method implements.

A method is fed one :class:`SampleRecord` every T_s (what the separator block reads from its
input ports, or what the offline replay reads from a ``timeseries.csv``) and returns
(F_inte_hat, F_aero_hat) in B [N] for that sample. Its state is a value, never kept on the
method object::

    estimator = make_estimator("centred", seed=45)
    state = estimator.initial_state()
    for record in records:
        state, F_inte_hat, F_aero_hat = advance(estimator, state, record)

``advance`` is the one entry point, used by the in-loop block (which keeps ``state`` in its
Drake abstract state) and by the replay, so both give the same numbers bit for bit. It
calls the method's own ``update``, after checking that the record's fields the method reads
are present and finite: a bad sample is recorded in the state and passed through
(F_inte_hat = F_obse, F_aero_hat = 0), and a method that raises is recorded and passed
through from then on; neither stops the loop.
"""

from __future__ import annotations

import abc
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from typing import Any, ClassVar, TypeVar

import numpy as np
from numpy.typing import NDArray

from hexsep.errors import FIT_ERRORS
from hexsep.physics.kinematics import rotation_from_quaternion
from hexsep.separation.model import EstimatorParams, resolved_tilt

RECORD_FIELDS = ("tau", "F", "rotor_speeds", "q_WB", "w_B", "v_B", "rotor_power")
"""Signal fields of a SampleRecord a method can read (besides t and phase)."""

MAX_LOGGED_EVENTS = 20
"""Bad samples and failures kept verbatim in the state; the rest are only counted."""


@dataclass(frozen=True, eq=False)
class SampleRecord:
    """One sample of everything a separation method may read, taken at time t.

    Attributes
    ----------
    t : sample time [s].
    phase : the separator's phase of this sample (hexsep.separation.phases: TAKEOFF -1,
        HOVER 0, CALIBRATION 1, INTERACTION 2): the window it belongs to.
    tau : (3,) observed disturbance torque in B [N m] (the observer's wrench_hat[0:3]).
    F : (3,) observed disturbance force in B [N] (wrench_hat[3:6]), F_obse.
    rotor_speeds : (6,) measured rotor speeds [rad/s].
    q_WB : (4,) attitude quaternion (w, x, y, z) of B in W, as in the plant state.
    w_B : (3,) angular velocity of B in W, expressed in B [rad/s].
    v_B : (3,) translational velocity of B's origin in W, expressed in B [m/s].
    rotor_power : (6,) per-rotor electrical power [W], or None where not measured.
    """

    t: float
    phase: int
    tau: NDArray[np.float64]
    F: NDArray[np.float64]
    rotor_speeds: NDArray[np.float64]
    q_WB: NDArray[np.float64]
    w_B: NDArray[np.float64]
    v_B: NDArray[np.float64]
    rotor_power: NDArray[np.float64] | None = None

    @property
    def wrench(self) -> NDArray[np.float64]:
        """(tau, F) in B, (6,) [N m, N]."""
        return np.concatenate([self.tau, self.F])

    @property
    def R_WB(self) -> NDArray[np.float64]:
        """Rotation matrix of q_WB (3, 3)."""
        return rotation_from_quaternion(self.q_WB)


@dataclass(frozen=True)
class StreamState:
    """What ``advance`` keeps around a method's own state.

    method : the method's state (whatever its ``initial_state`` returned).
    bad_samples : number of records refused (a field the method reads missing or not finite).
    failures : how many times the method raised; after the first it is passed through.
    events : the first MAX_LOGGED_EVENTS messages, "t = ... s: ...".
    """

    method: Any
    bad_samples: int = 0
    failures: int = 0
    events: tuple[str, ...] = field(default=())

    def __deepcopy__(self, memo):
        return self  # immutable; method states are immutable values too


class Estimator(abc.ABC):
    """A separation method as a streaming estimator: ``initial_state`` and pure ``update``.

    Subclasses set ``reads`` (the SampleRecord fields they use) and implement ``update``
    without side effects: the same (state, record) must always give the same result, and
    ``state`` must not be modified (return a new one).
    """

    name: ClassVar[str] = ""
    reads: ClassVar[tuple[str, ...]] = ("F",)

    def __init__(self, *, seed: int = 0, model: EstimatorParams | None = None) -> None:
        self.seed = int(seed)
        # What the method believes of the vehicle (never the plant's parameters); a tilt left
        # at 0 ("the controller's", unresolved outside a scenario) is the design tilt.
        self.model = resolved_tilt(EstimatorParams() if model is None else model)

    @abc.abstractmethod
    def initial_state(self) -> Any:
        """The method's state before the first sample."""

    @abc.abstractmethod
    def update(self, state: Any, record: SampleRecord
               ) -> tuple[Any, NDArray[np.float64], NDArray[np.float64]]:
        """(new state, F_inte_hat (3,), F_aero_hat (3,)) in B [N] for ``record``."""

    def describe(self, state: Any) -> dict:
        """JSON-able facts about ``state`` for the summary (fit, failure, window lengths)."""
        return {}


def pass_through(record: SampleRecord) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """(F_obse, 0): the estimate of a sample no method separates."""
    return np.array(record.F, dtype=float), np.zeros(3)


def bad_fields(estimator: Estimator, record: SampleRecord) -> list[str]:
    """Names of the fields ``estimator`` reads that are None or hold NaN / inf."""
    bad = []
    for name in ("F", *estimator.reads):
        value = getattr(record, name)
        # ndarray.all, not np.all: the per-sample check is in every replay's inner loop.
        if (value is None or not np.isfinite(value).all()) and name not in bad:
            bad.append(name)
    return bad


def _note(state: StreamState, message: str) -> tuple[str, ...]:
    if len(state.events) >= MAX_LOGGED_EVENTS:
        return state.events
    return (*state.events, message)


def advance(estimator: Estimator, state: StreamState, record: SampleRecord
            ) -> tuple[StreamState, NDArray[np.float64], NDArray[np.float64]]:
    """One sample through ``estimator``: (new state, F_inte_hat, F_aero_hat) in B [N].

    Never raises for a bad sample or a failing method (see the module docstring).
    """
    bad = bad_fields(estimator, record)
    if bad:
        missing = [n for n in bad if getattr(record, n) is None]
        what = "missing " if missing == bad else "non-finite or missing "
        message = f"t = {record.t:.3f} s: {what}{', '.join(bad)}; sample passed through"
        state = replace(state, bad_samples=state.bad_samples + 1, events=_note(state, message))
        return (state, *pass_through(record))
    if state.failures:
        return (state, *pass_through(record))
    try:
        method_state, F_inte_hat, F_aero_hat = estimator.update(state.method, record)
        if not (np.all(np.isfinite(F_inte_hat)) and np.all(np.isfinite(F_aero_hat))):
            raise ArithmeticError("the method's estimate is not finite")
    except FIT_ERRORS as e:
        message = f"t = {record.t:.3f} s: {type(e).__name__}: {e}; passed through from here"
        state = replace(state, failures=state.failures + 1, events=_note(state, message))
        return (state, *pass_through(record))
    return replace(state, method=method_state), F_inte_hat, F_aero_hat


def initial_stream_state(estimator: Estimator) -> StreamState:
    """The StreamState before the first sample."""
    return StreamState(method=estimator.initial_state())


EstimatorType = TypeVar("EstimatorType", bound=type[Estimator])

ESTIMATORS: dict[str, type[Estimator]] = {}
"""Registered streaming methods, name -> Estimator subclass; filled by register_estimator."""


def register_estimator(name: str) -> Callable[[EstimatorType], EstimatorType]:
    """Class decorator registering an Estimator subclass under ``name`` (once)."""
    if not isinstance(name, str) or not name:
        raise ValueError(f"method name must be a non-empty string, got {name!r}")

    def decorator(cls: EstimatorType) -> EstimatorType:
        if not (isinstance(cls, type) and issubclass(cls, Estimator)):
            raise TypeError(f"{cls!r} is not an Estimator subclass")
        if name in ESTIMATORS and ESTIMATORS[name] is not cls:
            raise ValueError(f"estimator {name!r} is already registered "
                             f"({ESTIMATORS[name].__qualname__})")
        cls.name = name
        ESTIMATORS[name] = cls
        return cls

    return decorator


def make_estimator(name: str, *, seed: int = 0, model: EstimatorParams | None = None,
                   **kwargs: Any) -> Estimator:
    """A new estimator of the method registered as ``name``, believing ``model`` (the
    scenario's estimator section, :func:`hexsep.scenario.believed_model`; default the stated
    mismatch of :class:`EstimatorParams`); unknown names list the known.

    Every vehicle quantity a method uses (the tool tip p_BE included) comes from ``model``:
    the plant's parameters have no way in.
    """
    try:
        cls = ESTIMATORS[name]
    except KeyError:
        known = ", ".join(sorted(ESTIMATORS)) or "none"
        raise ValueError(f"unknown separation method {name!r}; known methods: {known}") from None
    return cls(seed=seed, model=model, **kwargs)


def body_velocities(x: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """(w_B [rad/s], v_B [m/s]): the free body's velocities in W expressed in B.

    ``x`` is Drake's free-body state [q_WB (w, x, y, z), p_WB, w_WB_W, v_WB_W]. The separator
    block and the time-series log both call this, so their values are equal bit for bit.
    """
    R_BW = rotation_from_quaternion(x[0:4]).T
    return R_BW @ x[7:10], R_BW @ x[10:13]


def make_record(t: float, phase: int, wrench: NDArray[np.float64],
                rotor_speeds: NDArray[np.float64], q_WB: NDArray[np.float64],
                w_B: NDArray[np.float64], v_B: NDArray[np.float64],
                rotor_power: NDArray[np.float64] | None = None) -> SampleRecord:
    """A SampleRecord from the observer's wrench (tau, F) (6,) and the other signals."""
    wrench = np.asarray(wrench, dtype=float)
    return SampleRecord(
        t=float(t), phase=int(phase), tau=wrench[:3].copy(), F=wrench[3:].copy(),
        rotor_speeds=np.asarray(rotor_speeds, dtype=float).copy(),
        q_WB=np.asarray(q_WB, dtype=float).copy(), w_B=np.asarray(w_B, dtype=float).copy(),
        v_B=np.asarray(v_B, dtype=float).copy(),
        rotor_power=None if rotor_power is None else np.asarray(rotor_power, dtype=float).copy())
