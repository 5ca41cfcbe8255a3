"""``aero_model``: the wind from the rotor power telemetry, then the drag model.

s-CAFE's power method (Tomić et al.; notes §1) on hexsep's six tilted rotors, whose axes n_i
sample the inflow in six directions. For a wind v_w (W, m/s), rotor i at hub P_i sees
v_i = R_WB^T v_w - v_B + p_BPi x w_B (B) and, by momentum theory with the nominal parameters,

    v_z = n_i . v_i,  v_xy = |v_i - v_z n_i|,  T_i = k_f w_i^2 + k_z |w_i| v_z,
    v_h = sqrt(T_i / (2 rho A)),  v_ind^2 (v_xy^2 + (v_ind - v_z)^2) = v_h^4,
    P_i(v_w) = T_i (v_ind - v_z) + k_p |w_i|^3         (:func:`power_sensor.rotor_power`).

The six measured P_i give a nonlinear least-squares problem for the 3-D v_w; it is solved
recursively: one Gauss-Newton step per sample with a random-walk prior on v_w (an extended
Kalman filter, a numerical 6x3 Jacobian), the walk's rate not fixed but adapted to the wind
met: an interacting multiple-model bank of three rates (WIND_LEVELS, weighted by their
innovation likelihoods, :mod:`hexsep.separation.model_bank`), and R = sigma_P^2 I with
sigma_P^2 matched to the innovations (covariance matching from the believed telemetry noise,
within NOISE_BOUNDS). The aerodynamic wrench then follows
from the nominal drag model (:func:`aerodynamics.aerodynamic_wrench`: body drag at the
centre of pressure, rotor H-forces). Its deviation from its own hover mean,
m = F_a,model(v_w_hat) - mean_hover F_a,model, is the prior mean of the air's deviation in
``lever_arm``'s MAP split (:mod:`hexsep.separation.lever_arm`):

    F_inte_hat = L (dtau - p_BA x m, dF - m),

so across r = p_BE - p_BA the torque still decides, and along r (nearly the wall normal,
where the wrench sees nothing) the **unobservable direction is closed by the power**: the
air's change there is the drag model's change for the wind found from the telemetry, not
zero as in ``lever_arm``. Using the model only as a deviation from its hover mean keeps
what it does not explain (eq. 4.4's force wind, model error) in the hover baseline.

The model is the one the method believes (the scenario's estimator section,
:mod:`hexsep.separation.model`: tilt, k_f, k_m, arm, drag areas, centre of pressure, k_d,
k_z, disc radius, induced-power factor, per-rotor power offsets, the telemetry noise it
assumes), never the plant's. ``aero_ident`` (:class:`AeroIdentEstimator`) learns the drag
scales and the power model in free flight first. The wind estimate
is in the state (``fit.v_w``, ``describe``); scripts/aero_model_wind.py reports its error.
Assumes: the wind uniform over the airframe, the nominal momentum-theory power, telemetry
noise white at T_s. Source: s-CAFE's power method; rec. 1 of the thesis (§6.4).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np
from numpy.typing import NDArray

from hexsep.errors import FIT_ERRORS
from hexsep.physics.aerodynamics import (
    AeroModel,
    aerodynamic_wrench,
    make_aero_model,
    rotor_drag_matrices,
)
from hexsep.physics.allocation import rotor_axes, rotor_positions
from hexsep.physics.kinematics import rotation_from_quaternion
from hexsep.physics.rotor_power import profile_power_coefficient
from hexsep.separation.calibration_fit import CalibrationFitEstimator, WindowFitState
from hexsep.separation.ica import SeparationError
from hexsep.separation.model import EstimatorParams
from hexsep.separation.model_bank import (
    BankState,
    WalkBank,
    gaussian_log_likelihood,
    imm_step,
    initial_bank_state,
    matched_variance,
    noise_sample,
)
from hexsep.separation.phases import CALIBRATION, HOVER, INTERACTION, TAKEOFF
from hexsep.separation.physics import HoverFigures, hover_figures, lever_arm_gain
from hexsep.separation.stream import SampleRecord, pass_through, register_estimator

WIND_LEVELS = (0.003, 0.02, 0.1)
"""[m/s] the wind's random-walk rates per sample (T_s = 0.05 s) of the wind filters' model
bank (:mod:`hexsep.separation.model_bank`), from the winds the vehicle is built for:
0.003 (0.06 m/s per second) a steady mean wind's drift, the rate the identification used
alone (it keeps the vehicle's own motion, not a wind change, explaining the force);
0.1 (2 m/s per second) the rate of a strong change: moderate Dryden turbulence at 1 m
(MIL-F-8785C as :mod:`hexsep.physics.dryden` builds it, W20 3.8 m/s, 1.9 m/s airspeed: the
standard deviation of its change per sample is 0.068 / 0.083 / 0.115 m/s along u / v / w)
and a 3 m/s 1-cosine gust built over 1.5 s (peak rate 3 pi / 3 = 3.1 m/s per second, 0.16 m/s
per sample); 0.02 between them (geometric steps of about 6 and 5). Replaces one fixed rate
(0.05 in contact, 0.003 while identifying), each a compromise between lagging a gust and
following the telemetry noise."""

WIND_STAY = 0.95
"""[-] the Markov switching prior's probability that the wind keeps its model from one sample
to the next: a mean sojourn of 20 samples (1 s), the build-up time of a gust; the other
models share the remaining 5 %, so a model left for a while is found again within a few
samples when the innovations call for it."""

NOISE_FORGETTING = 1.0 / 200.0
"""[-] weight of each sample in the telemetry noise's covariance matching (an exponential
memory of 200 samples, 10 s: several hundred innovations, so one variance estimate is good to
about 10 %, and a gust of 1-2 s moves it little)."""

NOISE_BOUNDS = (0.5, 2.0)
"""[-] the matched telemetry noise's standard deviation stays within these multiples of the
believed one (EstimatorParams.power_noise). The bank's likelihoods are only as right as R:
with the default mismatch's 30 % low noise (0.35 W believed, 0.5 W in the plant) every
innovation looks too large, and the fastest walk, whose S is largest, won in still air
(aero_ident on no_disturbance seed 0: probabilities 0.08 / 0.08 / 0.83 at the end of the
run; 0.41 / 0.39 / 0.20 with the noise matched). A factor two either way covers a datasheet's
noise figure; beyond it the believed model is wrong in more than its noise."""

WIND_PRIOR_STD = 3.0
"""[m/s] the initial wind's standard deviation per axis (nothing known)."""

JACOBIAN_STEP = 0.01
"""[m/s] finite-difference step of the power Jacobian."""

MAX_STEP = 0.3
"""[m/s] the largest change of the wind estimate in one sample (a trust region: a linearised
jump of several m/s from the first samples lands in another root of the quadratic terms):
three standard deviations of the fastest model's walk (WIND_LEVELS), so that the trust region
does not cap a change the bank believes (at 0.1 m/s it held the clairvoyant's wind 2 m/s per
second behind a gust's 3.1)."""

# Column layout of one window sample: power 6, speeds 6, q 4, w 3, v 3, tau 3, F 3 (F last, as
# the separator's F_prio view takes the last three columns).
_POWER, _SPEEDS, _Q, _W, _V, _TAU, _F = (slice(0, 6), slice(6, 12), slice(12, 16),
                                         slice(16, 19), slice(19, 22), slice(22, 25),
                                         slice(25, 28))


@dataclass(frozen=True, eq=False)
class AeroWindowState(WindowFitState):
    """The windows, plus the wind filter run over hover and calibration."""

    v_w: NDArray[np.float64] = field(default_factory=lambda: np.zeros(3))
    P: NDArray[np.float64] = field(default_factory=lambda: WIND_PRIOR_STD**2 * np.eye(3))
    bank: BankState | None = None  # the wind bank's models (None: not started)
    power_var: float | None = None  # matched telemetry noise variance [W^2] (None: believed)
    forces: NDArray[np.float64] = field(default_factory=lambda: np.zeros((0, 3)))
    # The models the filter runs with once identified (None: the estimator's believed ones).
    power_model: Any = None
    drag_model: Any = None
    use_model: bool = True  # False: the air model was refused (the split is lever_arm's)


@dataclass(frozen=True, eq=False)
class AeroModelFit:
    """The wind filter's state and the hover offset b."""

    hover: HoverFigures
    v_w: NDArray[np.float64]  # (3,) wind estimate in W [m/s]
    P: NDArray[np.float64]  # (3, 3) its covariance
    F_model0: NDArray[np.float64]  # (3,) the drag model's hover mean [N] in B
    L: NDArray[np.float64]  # (3, 6) lever_arm's gain
    samples: int = 0
    bank: BankState | None = None  # the wind bank's models
    power_var: float | None = None  # matched telemetry noise variance [W^2]
    power_model: Any = None  # identified models (None: the believed ones)
    drag_model: Any = None
    use_model: bool = True

    def to_dict(self) -> dict:
        return {**self.hover.to_dict(), "v_w": self.v_w.tolist(),
                "v_w_std": np.sqrt(np.diag(self.P)).tolist(),
                "F_model0": self.F_model0.tolist(),
                "wind_model_probabilities": None if self.bank is None else self.bank.mu.tolist(),
                "power_noise_matched": None if self.power_var is None
                else math.sqrt(self.power_var),
                "samples": self.samples}


NEWTON_ITERATIONS = 6
"""Newton steps of the vectorised induced-velocity solve from the axial-flow root. Over
v_h in [4, 5] m/s, |v_z| <= 3.5 m/s, v_xy <= 5 m/s (hover v_h is 4.3 m/s) the largest
difference to the sensor's safeguarded solve is 1.6e-10 m/s (3 steps: 0.02 m/s);
tests/test_methods_physics.py checks the powers against :func:`power_sensor.rotor_power`."""


def induced_velocities(v_h: NDArray[np.float64], v_z: NDArray[np.float64],
                       v_xy: NDArray[np.float64]) -> NDArray[np.float64]:
    """v_ind solving v^2 (v_xy^2 + (v - v_z)^2) = v_h^4 element-wise: Newton from the root of
    the axial flow, v (v - v_z) = v_h^2 (exact for v_xy = 0); v_h > 0."""
    h4 = v_h**4
    v = 0.5 * v_z + np.sqrt(0.25 * v_z * v_z + v_h * v_h)
    for _ in range(NEWTON_ITERATIONS):
        d = v - v_z
        a = v_xy * v_xy + d * d
        v = v - (v * v * a - h4) / (2.0 * v * a + 2.0 * v * v * d)
    return v


class PowerModel:
    """The believed rotors' momentum-theory power P(v) (:func:`rotor_power.rotor_power`),
    vectorised over the six rotors and over several airspeeds at once:
    P_i = T_i (kappa v_ind - v_z) + k_p |w|^3 + o_i with the model's kappa and offsets o."""

    def __init__(self, model: EstimatorParams, *, kappa: float | None = None,
                 offsets=None, k_z_scale: float = 1.0) -> None:
        self.positions = rotor_positions(model.arm_length)
        self.axes = rotor_axes(math.radians(model.tilt_deg))
        self.k_f = model.thrust_ratio
        self.k_z = model.rotor_inflow_drag * k_z_scale
        self.two_rho_A = 2.0 * model.air_density * math.pi * model.rotor_radius**2
        self.k_p = profile_power_coefficient(model.thrust_ratio, model.moment_ratio,
                                             model.air_density, model.rotor_radius)
        self.kappa = model.induced_power_factor if kappa is None else float(kappa)
        self.offsets = np.asarray(model.power_offset if offsets is None else offsets, float)

    def powers(self, v_rel_B, w_B, speeds) -> NDArray[np.float64]:
        """(m, 6) powers [W] for m airspeeds v_rel_B (m, 3) at the CoM [m/s] in B."""
        hubs = np.asarray(v_rel_B, float)[:, None, :] + np.cross(self.positions, w_B)[None]
        v_z = np.einsum("mij,ij->mi", hubs, self.axes)
        v_xy = np.sqrt(np.maximum(0.0, np.einsum("mij,mij->mi", hubs, hubs) - v_z * v_z))
        w = np.abs(np.asarray(speeds, float))[None, :]
        thrust = np.maximum(0.0, self.k_f * w * w + self.k_z * w * v_z)
        v_h = np.sqrt(np.maximum(thrust, 1e-9) / self.two_rho_A)
        return (thrust * (self.kappa * induced_velocities(v_h, v_z, v_xy) - v_z)
                + self.k_p * w**3 + self.offsets[None, :])


@register_estimator("aero_model")
class AeroModelEstimator(CalibrationFitEstimator):
    """Wind from rotor power (EKF over the 3-D wind), drag model subtracted."""

    channels = "all"
    reads = ("F", "tau", "rotor_speeds", "q_WB", "w_B", "v_B", "rotor_power")

    def __init__(self, *, seed: int = 0, model: EstimatorParams | None = None,
                 power_noise: float | None = None,
                 wind_bank: WalkBank | None = None) -> None:
        super().__init__(seed=seed, model=model)
        if wind_bank is not None and not isinstance(wind_bank, WalkBank):
            raise ValueError(f"{self.name} wind_bank must be a WalkBank (rates [m/s] per sample "
                             f"and a stay probability), got {wind_bank!r}")
        self.wind_bank = wind_bank or WalkBank(WIND_LEVELS, WIND_STAY)
        self.p_BE = np.asarray(self.model.p_BE, dtype=float)  # the believed tool tip
        self.power_model = PowerModel(self.model)
        self.drag_model = make_aero_model(self.model, self.model)  # duck-typed: the belief
        sigma = self.model.power_noise if power_noise is None else power_noise
        if not (np.isfinite(sigma) and sigma > 0):
            raise ValueError(f"aero_model power_noise must be a positive number [W], "
                             f"got {power_noise!r}")
        self.R = float(sigma) ** 2 * np.eye(6)
        self.power_var_bounds = tuple((b * float(sigma)) ** 2 for b in NOISE_BOUNDS)

    def window_sample(self, record: SampleRecord) -> NDArray[np.float64]:
        return np.concatenate([record.rotor_power, record.rotor_speeds, record.q_WB,
                               record.w_B, record.v_B, record.tau, record.F])

    def matched_power_var(self, power_var, sample) -> float:
        """The telemetry noise variance [W^2] after one covariance-matching sample
        (:func:`model_bank.matched_variance`, NOISE_FORGETTING, within NOISE_BOUNDS)."""
        previous = self.R[0, 0] if power_var is None else power_var
        return matched_variance(previous, sample, NOISE_FORGETTING, *self.power_var_bounds)

    def wind_step(self, v_w, P, sample, power_model=None, bank=None, power_var=None):
        """(v_w, P, bank, power_var) after one cycle of the wind bank
        (:func:`model_bank.imm_step`) on the sample's six powers: per walk rate of
        ``wind_bank`` one EKF update linearised at that model's mixed wind, its step inside
        the MAX_STEP trust region, with R = power_var I (None: the believed noise); (v_w, P)
        the bank's output; power_var then matched to the innovations. ``bank`` None: every
        model starts at (v_w, P)."""
        power_model = power_model or self.power_model
        bank = initial_bank_state(self.wind_bank, v_w, P) if bank is None else bank
        R = (self.R[0, 0] if power_var is None else power_var) * np.eye(6)
        R_WB = rotation_from_quaternion(sample[_Q])
        v_B, w_B, speeds = sample[_V], sample[_W], sample[_SPEEDS]

        batch = {}

        def prepare(x0s):
            """Every model's four powers (its wind and the three steps) in one evaluation."""
            v_rel = [(x0 + np.vstack([np.zeros(3), JACOBIAN_STEP * np.eye(3)])) @ R_WB - v_B
                     for x0 in x0s]  # R^T v per row, (4, 3) per model
            powers = power_model.powers(np.vstack(v_rel), w_B, speeds)
            batch.update((j, powers[4 * j:4 * j + 4]) for j in range(len(x0s)))
            batch["next"] = 0

        def update(x0, P_prior):
            j = batch["next"]
            batch["next"] = j + 1
            powers = batch[j]
            base = powers[0]
            J = (powers[1:] - base).T / JACOBIAN_STEP  # (6, 3)
            nu = sample[_POWER] - base
            JPJ = J @ P_prior @ J.T
            S = JPJ + R
            K = np.linalg.solve(S, J @ P_prior).T
            step = K @ nu
            norm = float(np.linalg.norm(step))
            if norm > MAX_STEP:  # a trust region: the powers are quadratic in the in-plane flow
                step = step * (MAX_STEP / norm)
            I_KJ = np.eye(3) - K @ J
            return (x0 + step, I_KJ @ P_prior @ I_KJ.T + K @ R @ K.T,
                    gaussian_log_likelihood(nu, S), noise_sample(nu, JPJ))

        bank, s = imm_step(bank, self.wind_bank, np.ones(3, bool), update, prepare)
        return (*bank.combined(), bank, self.matched_power_var(power_var, s))

    def model_force(self, v_w, sample, drag_model=None) -> NDArray[np.float64]:
        """F_a,model [N] in B of the wind v_w (W) for the sample's state."""
        R_WB = rotation_from_quaternion(sample[_Q])
        wrench = aerodynamic_wrench(drag_model or self.drag_model, R_WB.T @ v_w - sample[_V],
                                    sample[_W], sample[_SPEEDS])
        return np.array(wrench[3:])

    def initial_state(self) -> AeroWindowState:
        return AeroWindowState()

    def update(self, state: AeroWindowState, record: SampleRecord):
        """The wind filter runs on every hover and calibration sample (so the fit at the first
        interaction sample costs no more than a sample); then as CalibrationFitEstimator."""
        if record.phase in (HOVER, CALIBRATION):
            sample = self.window_sample(record)
            v_w, P, bank, power_var = self.wind_step(state.v_w, state.P, sample,
                                                     state.power_model, state.bank,
                                                     state.power_var)
            forces = state.forces
            if record.phase == HOVER:
                forces = np.vstack([forces, self.model_force(v_w, sample, state.drag_model)])
            state = replace(state, v_w=v_w, P=P, bank=bank, power_var=power_var,
                            forces=forces)
        elif record.phase == INTERACTION and not state.fitted:
            try:
                state = replace(state, fit=self.fit_running(state), fitted=True)
            except FIT_ERRORS as e:
                state = replace(state, failure=f"{type(e).__name__}: {e}", fitted=True)
        return super().update(state, record)

    def fit_running(self, state: AeroWindowState) -> AeroModelFit:
        """The fit from the hover window and the wind filter run over hover and calibration."""
        hover = hover_figures(state.prio[:, 22:28], self.model.p_BCp_array())
        # The model's hover mean from the hover's second half (the filter has converged).
        F_model0 = state.forces[len(state.forces) // 2:].mean(axis=0)
        L = lever_arm_gain(self.p_BE, hover.p_BA, hover.Sigma_F, hover.R_tau)
        return AeroModelFit(hover, state.v_w, state.P, F_model0, L, bank=state.bank,
                            power_var=state.power_var,
                            power_model=state.power_model, drag_model=state.drag_model,
                            use_model=state.use_model)

    def fit(self, prio, cali) -> AeroModelFit:
        """Not used: ``update`` fits from the running wind filter (:meth:`fit_running`)."""
        raise SeparationError("aero_model fits from its running state, not from windows")

    def estimate(self, fit: AeroModelFit, record: SampleRecord):
        return self.advance_fit(fit, record)[1:]

    def advance_fit(self, fit: AeroModelFit, record: SampleRecord):
        sample = self.window_sample(record)
        v_w, P, bank, power_var = self.wind_step(fit.v_w, fit.P, sample, fit.power_model,
                                                 fit.bank, fit.power_var)
        F = np.asarray(record.F, dtype=float)
        m = self.model_force(v_w, sample, fit.drag_model) - fit.F_model0  # the air's change
        if not fit.use_model:
            m = np.zeros(3)  # the air model was refused: lever_arm's split
        dF = F - fit.hover.F0 - m
        dtau = np.asarray(record.tau, float) - fit.hover.tau0 - np.cross(fit.hover.p_BA, m)
        F_inte_hat = fit.L @ np.concatenate([dtau, dF])
        return (replace(fit, v_w=v_w, P=P, bank=bank, power_var=power_var,
                        samples=fit.samples + 1), F_inte_hat,
                F - F_inte_hat)


# ---------------------------------------------------------------------------------------------
# Identification in free flight

IDENT_NAMES = ("drag_area_scale", "rotor_drag_scale", "rotor_inflow_drag_scale",
               "induced_power_factor", "power_offset_1", "power_offset_2", "power_offset_3",
               "power_offset_4", "power_offset_5", "power_offset_6")
"""The identified parameters, after the wind (3) in the augmented state."""

PARAM_PRIOR_STD = np.array([0.3, 0.3, 0.3, 0.15, 3.0, 3.0, 3.0, 3.0, 3.0, 3.0])
"""Prior standard deviations about the believed values: the drag scales 30 % (the stated
uncertainty of drag estimates), kappa 0.15 (its range 1.0-1.3), offsets 3 W (a few W)."""

PARAM_WALK = np.array([1e-3, 1e-3, 1e-3, 5e-4, 0.01, 0.01, 0.01, 0.01, 0.01, 0.01])
"""Random walk of the parameters per sample (keeps the filter able to move; tiny)."""

PARAM_RANGE = ((0.0, 3.0), (0.0, 3.0), (0.0, 3.0), (0.8, 1.6)) + ((-20.0, 20.0),) * 6
"""A value outside its range is not believed: the believed one is kept (reported). A drag
scale may be 0: a plant whose air force does not depend on the airspeed (eq. 4.4's force
wind) is identified as such."""

EXCITED_RATIO = 0.7
"""A parameter counts as identified when its posterior std is below this share of its prior
std; otherwise the data did not excite it and the believed value is kept (reported)."""

IDENT_SETTLE = 1.0
"""[s] samples before this time are skipped (the observer starts at rest, W_hat = 0)."""

IDENT_DELAY = 20
"""[samples] a free-flight sample enters the identification only this many samples (1 s) later,
if no contact has been declared meanwhile: the contact trigger fires at a 1 N jump, so the
last samples before it already carry a growing contact force (gust_45 seed 0: F_obse - F_aero
0.30 N RMS along y over the hover window, 0.02 N in the take-off); they are dropped."""

IDENT_WIND_LEVELS = WIND_LEVELS
"""[m/s] the wind's random-walk rates per sample of the identification's model bank: those
of the contact's filter. A single slow walk (0.003 m/s per sample, the slow model here) had
to be slower than a fast one (0.05), so that the vehicle's own motion, not a wind change,
explained the force changes it makes (with 0.05 the filter followed the approach's 1 m/s with
the wind: rotor drag scale 2.35 against the plant's 0.80 on gust_45 seed 0); but in
turbulence it left 0.37-0.47 N of the free-flight force unexplained and the air model was
refused. In the bank the slow model wins while the wind is steady and the fast one where
the powers say the wind moves; the vehicle's own motion is kept from the wind by
IDENT_MOTION_GATE."""

IDENT_MOTION_GATE = 0.15
"""[m/s] while the body's own speed |v_B| exceeds this, the identification's model set is its
slow walk alone (a variable-structure multiple-model estimator: the model set follows what is
known, Li & Bar-Shalom, "Multiple-model estimation with variable structure", IEEE Trans.
Automatic Control 41(4), 1996). The vehicle's own known motion must be explained by the
parameters, not by a wind change: with the full bank through the take-off (0.5-1.1 m/s) the
middle walk won (probability 0.67) and carried the take-off's airspeed as wind (0.87 m/s
error along y, rotor inflow drag scale 5.0 against the plant's 1.29 on no_disturbance seed 0).
0.15 m/s lies above the hover's own motion in turbulence (at most 0.09 m/s over 8-18 s of
turbulence_severe seed 0) and below the take-off's and the approach's (0.2 m/s)."""

IEKF_ITERATIONS = 8
"""Most relinearisations of one identification update (the first samples, from a wind known
to 3 m/s, need several; later ones one or two)."""

IEKF_TOL = 1e-3
"""[m/s] the wind's change below which the relinearisation stops."""

PARAM_STEP = 1e-3
"""Finite-difference step of the parameter Jacobian (scales, kappa; W for offsets)."""


@dataclass(frozen=True, eq=False)
class IdentState(AeroWindowState):
    """The augmented filter x = (v_w (3), theta (10)) run in free flight, then frozen."""

    x: NDArray[np.float64] | None = None
    Px: NDArray[np.float64] | None = None
    ident_samples: int = 0
    ident_bank: BankState | None = None  # the identification's bank (None: not started)
    pending: tuple = ()  # the last IDENT_DELAY free-flight samples, not yet used
    ident_failure: str = ""  # why the identification stopped ("" while it runs or ran)
    force_sq: float = 0.0  # sum of |F_obse - F_model|^2 after each update [N^2]
    force_n: int = 0
    residual_sum: NDArray[np.float64] = field(default_factory=lambda: np.zeros(6))  # [W]
    residual_count: int = 0  # calibration samples in residual_sum
    ident: dict | None = None  # what the identification found (set when frozen)


@register_estimator("aero_ident")
class AeroIdentEstimator(AeroModelEstimator):
    """``aero_model`` whose drag scales and power model are identified in free flight.

    During take-off, hover and approach (no contact) F_obse is the air plus the observer's own
    error, so each sample is a labelled example of the air: an extended Kalman filter on
    x = (v_w, a_body, a_kd, a_kz, kappa, o_1..o_6) with the measurement (P_1..6, F_obse),

        P_i = T_i (kappa v_ind,i - v_z,i) + k_p |w_i|^3 + o_i,   T_i = k_f w_i^2 + a_kz k_z |w_i| v_z,i
        F = a_body F_body(v) + a_kd F_kd(v) + a_kz F_kz(v),      v = R^T v_w - v_B

    (the believed k_f, k_p, drag areas, k_d, k_z scaled), R = diag(sigma_P^2, sigma_F^2) from
    the believed noise levels, a random-walk wind and near-constant parameters. The vehicle's
    own known motion (take-off, approach, an identification pattern when the trajectory has
    one) changes the airspeed by known amounts, which is what tells the parameters from the
    wind. At the first contact sample the parameters freeze: each one whose posterior std fell
    below EXCITED_RATIO of its prior and that lies in PARAM_RANGE is used, the others keep the
    believed value (reported in ``describe``); then ``aero_model``'s wind filter and split run
    with the identified models. An identification that fails (a singular update) falls back
    to the believed model entirely, and says so.
    """

    def __init__(self, *, seed: int = 0, model: EstimatorParams | None = None,
                 power_noise: float | None = None,
                 wind_bank: WalkBank | None = None,
                 ident_wind_bank: WalkBank | None = None) -> None:
        super().__init__(seed=seed, model=model, power_noise=power_noise,
                         wind_bank=wind_bank)
        if ident_wind_bank is not None and not isinstance(ident_wind_bank, WalkBank):
            raise ValueError(f"aero_ident ident_wind_bank must be a WalkBank (rates [m/s] per "
                             f"sample and a stay probability), got {ident_wind_bank!r}")
        self.ident_wind_bank = ident_wind_bank or WalkBank(IDENT_WIND_LEVELS, WIND_STAY)
        self._ident_slow_bank = WalkBank(self.ident_wind_bank.levels[:1], 1.0)
        positions = rotor_positions(self.model.arm_length)
        axes = rotor_axes(math.radians(self.model.tilt_deg))
        self._G_d = rotor_drag_matrices(positions, axes, 1.0, 0.0)
        self._G_z = rotor_drag_matrices(positions, axes, 0.0, 1.0)
        # predict_many's constants (the believed geometry and rotors)
        m = self.model
        self._positions, self._axes = positions, axes
        self._two_rho_A = 2.0 * m.air_density * math.pi * m.rotor_radius**2
        self._k_p = profile_power_coefficient(m.thrust_ratio, m.moment_ratio, m.air_density,
                                              m.rotor_radius)
        self._p_BCp = np.asarray(m.p_BCp, float)
        self._half_rho_CdA = 0.5 * m.air_density * np.asarray(m.drag_area, float)
        self._believed = np.concatenate([[1.0, 1.0, 1.0, self.model.induced_power_factor],
                                         np.asarray(self.model.power_offset, float)])
        self._R_aug = np.diag(np.concatenate([
            np.full(6, float(np.sqrt(self.R[0, 0])) ** 2),
            np.full(3, self.model.force_noise**2)]))

    def models_of(self, theta) -> tuple[PowerModel, AeroModel]:
        """(power model, drag model) of the parameters theta (10)."""
        a_body, a_kd, a_kz, kappa = theta[:4]
        power = PowerModel(self.model, kappa=kappa, offsets=theta[4:], k_z_scale=a_kz)
        m = self.model
        drag = AeroModel(a_kd * m.rotor_drag * self._G_d + a_kz * m.rotor_inflow_drag * self._G_z,
                         tuple(0.5 * m.air_density * a_body * a for a in m.drag_area),
                         tuple(float(v) for v in m.p_BCp))
        return power, drag

    def predict(self, x, sample) -> NDArray[np.float64]:
        """(P (6), F (3)) the augmented model predicts for the sample."""
        return self.predict_many(np.asarray(x, float)[None, :], sample)[0]

    def predict_many(self, X, sample) -> NDArray[np.float64]:
        """(m, 9) [P (6), F (3)] for m augmented states X (m, 13) at once: the models of
        :meth:`models_of` row by row, P as :meth:`PowerModel.powers` and F as
        :func:`aerodynamic_wrench`'s force, written out because F is linear in the three
        drag scales, F = a_body F_body + a_kd F_kd + a_kz F_kz, and P depends on theta only
        through a_kz (the inflow's thrust change), kappa and the offsets."""
        m = self.model
        R_WB = rotation_from_quaternion(sample[_Q])
        w_B, speeds = np.asarray(sample[_W], float), np.abs(np.asarray(sample[_SPEEDS], float))
        v_rel = X[:, :3] @ R_WB - sample[_V]  # rows R^T v_w - v_B
        a_body, a_kd, a_kz, kappa = X[:, 3:4], X[:, 4:5], X[:, 5:6], X[:, 6:7]
        hubs = v_rel[:, None, :] + np.cross(self._positions, w_B)[None]
        v_z = np.einsum("mij,ij->mi", hubs, self._axes)
        v_xy = np.sqrt(np.maximum(0.0, np.einsum("mij,mij->mi", hubs, hubs) - v_z * v_z))
        thrust = np.maximum(0.0, m.thrust_ratio * speeds * speeds
                            + a_kz * m.rotor_inflow_drag * speeds * v_z)
        v_h = np.sqrt(np.maximum(thrust, 1e-9) / self._two_rho_A)
        P = (thrust * (kappa * induced_velocities(v_h, v_z, v_xy) - v_z)
             + self._k_p * speeds**3 + X[:, 7:13])
        u = v_rel + np.cross(self._p_BCp, w_B)  # the air at the centre of pressure
        F_body = self._half_rho_CdA * np.linalg.norm(u, axis=1)[:, None] * u
        twist = np.hstack([v_rel, np.broadcast_to(w_B, v_rel.shape)])  # (m, 6)
        rotor_speeds = np.asarray(sample[_SPEEDS], float)
        F_kd = twist @ (rotor_speeds @ self._G_d).reshape(6, 6)[3:].T  # H-forces, unit k_d
        F_kz = twist @ (rotor_speeds @ self._G_z).reshape(6, 6)[3:].T  # and unit k_z
        F = a_body * F_body + a_kd * (m.rotor_drag * F_kd) + a_kz * (m.rotor_inflow_drag * F_kz)
        return np.hstack([P, F])

    def jacobian(self, x, sample):
        """(h(x) (9,), dh/dx (9, n)) by forward differences, the n + 1 states in one batch."""
        n = len(x)
        steps = np.concatenate([np.full(3, JACOBIAN_STEP), np.full(n - 3, PARAM_STEP)])
        h = self.predict_many(np.vstack([x, x + np.diag(steps)]), sample)
        return h[0], (h[1:] - h[0]).T / steps

    @staticmethod
    def moving(sample) -> bool:
        """True while the body's own speed exceeds IDENT_MOTION_GATE."""
        return float(np.linalg.norm(sample[_V])) > IDENT_MOTION_GATE

    def ident_step(self, x, Px, sample, bank=None, power_var=None):
        """(x, Px, bank, power_var) after one cycle of the identification's wind bank
        (:func:`model_bank.imm_step`; ``bank`` None: every model starts at (x, Px)): per walk
        rate of the wind an augmented iterated-EKF update on (P, F_obse) from that model's
        mixed state, relinearised at its own result (Gauss-Newton on the prior and the
        sample) while the wind moves by more than IEKF_TOL, at most IEKF_ITERATIONS times; no
        trust region, so the covariance stays that of the step taken. A model's likelihood is
        that of its innovation at its prior (the first linearisation); (x, Px) the output.
        The powers' noise is power_var (None: the believed), matched to the power
        innovations as in :meth:`wind_step`. While the body moves faster than
        IDENT_MOTION_GATE the model set is the slowest walk alone (every model then restarts
        from it). Returns (x, Px, bank, power_var)."""
        n = len(x)
        bank = initial_bank_state(self.ident_wind_bank, x, Px) if bank is None else bank
        R_aug = self._R_aug.copy()
        if power_var is not None:
            R_aug[:6, :6] = power_var * np.eye(6)
        z = np.concatenate([sample[_POWER], sample[_F]])
        param_walk = np.diag(np.concatenate([np.zeros(3), PARAM_WALK**2]))

        def update(prior, P_prior):
            P_prior = P_prior + param_walk
            xi = prior
            log_likelihood = None
            for _ in range(IEKF_ITERATIONS):
                h, J = self.jacobian(xi, sample)
                JPJ = J @ P_prior @ J.T
                S = JPJ + R_aug
                if log_likelihood is None:
                    log_likelihood = gaussian_log_likelihood(z - h, S)
                    statistic = noise_sample((z - h)[:6], JPJ[:6, :6])
                K = np.linalg.solve(S, J @ P_prior).T
                new = prior + K @ (z - h - J @ (prior - xi))
                moved = float(np.linalg.norm(new[:3] - xi[:3]))
                xi = new
                if moved < IEKF_TOL:
                    break
            I_KJ = np.eye(n) - K @ J
            return (xi, I_KJ @ P_prior @ I_KJ.T + K @ R_aug @ K.T, log_likelihood,
                    statistic)

        walking = np.arange(n) < 3  # the wind walks by the bank's rates; theta by PARAM_WALK
        if self.moving(sample):
            slow = BankState(bank.means[:1], bank.covariances[:1], np.ones(1))
            slow, s = imm_step(slow, self._ident_slow_bank, walking, update)
            r = len(bank.mu)
            bank = BankState(np.repeat(slow.means, r, axis=0),
                             np.repeat(slow.covariances, r, axis=0), np.eye(r)[0])
        else:
            bank, s = imm_step(bank, self.ident_wind_bank, walking, update)
        return (*bank.combined(), bank, self.matched_power_var(power_var, s))

    def initial_state(self) -> IdentState:
        x = np.concatenate([np.zeros(3), self._believed])
        Px = np.diag(np.concatenate([np.full(3, WIND_PRIOR_STD**2), PARAM_PRIOR_STD**2]))
        return IdentState(x=x, Px=Px)

    def freeze(self, state: IdentState) -> IdentState:
        """The identified models from the free-flight filter, parameter by parameter."""
        theta = self._believed.copy()
        fit_rms = math.sqrt(state.force_sq / state.force_n) if state.force_n else None
        report = {"samples": state.ident_samples, "status": "identified", "parameters": {},
                  "force_residual_rms": fit_rms,
                  "wind_model_probabilities": None if state.ident_bank is None
                  else state.ident_bank.mu.tolist(),
                  "believed": dict(zip(IDENT_NAMES, self._believed.tolist(), strict=True))}
        if state.ident_failure or state.ident_samples == 0:
            cause = state.ident_failure or "no free-flight sample"
            report.update(status=f"fell back to the believed model: {cause}")
        else:
            std = np.sqrt(np.diag(state.Px)[3:])
            for j, name in enumerate(IDENT_NAMES):
                value, ratio = float(state.x[3 + j]), float(std[j] / PARAM_PRIOR_STD[j])
                low, high = PARAM_RANGE[j]
                if not np.isfinite(value):
                    used, why = False, "not finite"
                elif ratio > EXCITED_RATIO:
                    used, why = False, (f"not excited (posterior std {ratio:.2f} of the "
                                        f"prior's)")
                elif not low <= value <= high:
                    used, why = False, f"out of range [{low}, {high}]"
                else:
                    used, why = True, ""
                if used:
                    theta[j] = value
                report["parameters"][name] = {"estimate": value, "std": float(std[j]),
                                              "used": used, "why_not": why}
            if not any(p["used"] for p in report["parameters"].values()):
                report["status"] = "fell back to the believed model: nothing identified"
        report["identified"] = dict(zip(IDENT_NAMES, theta.tolist(), strict=True))
        use_model = True
        if fit_rms is not None and fit_rms > self.model.force_noise:
            use_model = False  # the airspeed model does not explain the free-flight force
            report["status"] = (
                f"air model refused: it leaves {fit_rms:.3f} N RMS of the free-flight force "
                f"unexplained, more than the assumed force noise {self.model.force_noise} N "
                "(the air force does not follow the airspeed); lever_arm's split is used")
        power, drag = self.models_of(theta)
        v_w = state.x[:3].copy() if state.ident_samples else state.v_w
        P = state.Px[:3, :3].copy() if state.ident_samples else state.P
        # The hover's model forces again, with the frozen drag model at the frozen wind
        # (aero_model's F_model0 is their mean over the hover's second half).
        forces = np.array([self.model_force(v_w, row, drag) for row in state.prio]
                          ).reshape(-1, 3)
        # The contact's bank starts from the identification's wind models (same rates).
        bank = (state.ident_bank.part(slice(0, 3)) if state.ident_bank is not None
                and self.ident_wind_bank.levels == self.wind_bank.levels else None)
        return replace(state, power_model=power, drag_model=drag, ident=report, v_w=v_w, P=P,
                       bank=bank, forces=forces, use_model=use_model)

    def update(self, state: IdentState, record: SampleRecord):
        free = record.phase in (TAKEOFF, HOVER)
        if (free and state.power_model is None and not state.ident_failure
                and record.t >= IDENT_SETTLE):
            pending = (*state.pending, self.window_sample(record))
            state = replace(state, pending=pending[-IDENT_DELAY:])
            sample = pending[0] if len(pending) > IDENT_DELAY else None
        else:
            sample = None
        if sample is not None:
            try:
                x, Px, bank, power_var = self.ident_step(state.x, state.Px, sample,
                                                         state.ident_bank, state.power_var)
                if not (np.all(np.isfinite(x)) and np.all(np.isfinite(Px))):
                    raise ArithmeticError("the identification filter left the finite numbers")
                r = sample[_F] - self.predict(x, sample)[6:]
                state = replace(state, x=x, Px=Px, ident_bank=bank, power_var=power_var,
                                ident_samples=state.ident_samples + 1,
                                force_sq=state.force_sq + float(r @ r),
                                force_n=state.force_n + 1)
            except (ArithmeticError, np.linalg.LinAlgError) as e:
                state = replace(state, ident_failure=f"{type(e).__name__}: {e}")
        if record.phase == HOVER:  # the hover window; the wind is the augmented filter's
            sample = self.window_sample(record)
            prio = np.vstack([state.prio, sample]) if state.prio.size else sample[None, :]
            return (replace(state, prio=prio), *pass_through(record))
        if record.phase in (CALIBRATION, INTERACTION) and state.power_model is None:
            state = self.freeze(state)  # contact: the parameters stop here
        if record.phase == CALIBRATION:
            # The slow-wind prior of the calibration (lever_arm's): the wind held at its
            # free-flight value, the power residual of each rotor at the contact's operating
            # point is collected (the thrust there differs; a kappa or offset error that
            # cancelled in free flight does not) and re-zeroed at the first interaction sample.
            sample = self.window_sample(record)
            residual = sample[_POWER] - state.power_model.powers(
                (rotation_from_quaternion(sample[_Q]).T @ state.v_w - sample[_V])[None, :],
                sample[_W], sample[_SPEEDS])[0]
            state = replace(state, residual_sum=state.residual_sum + residual,
                            residual_count=state.residual_count + 1)
            return CalibrationFitEstimator.update(self, state, record)
        if record.phase == INTERACTION and not state.fitted and state.residual_count:
            rezero = state.residual_sum / state.residual_count
            pm = state.power_model
            power = PowerModel(self.model, kappa=pm.kappa, offsets=pm.offsets + rezero,
                               k_z_scale=pm.k_z / self.model.rotor_inflow_drag
                               if self.model.rotor_inflow_drag else 1.0)
            ident = {**(state.ident or {}), "contact_rezero_W": rezero.tolist()}
            state = replace(state, power_model=power, ident=ident)
        return super().update(state, record)

    def describe(self, state: IdentState) -> dict:
        out = super().describe(state)
        out["identification"] = state.ident
        return out
