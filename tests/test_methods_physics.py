"""``lever_arm``, ``filter_bank``, ``kalman`` on hand-made wrenches, known answers."""

import numpy as np
import pytest
from mixtures import run_records
from scipy.stats import chi2

from hexsep.scenario import LoadScenario
from hexsep.separation import SeparationError, make_estimator
from hexsep.separation.kalman import kalman_step
from hexsep.separation.phases import CALIBRATION, HOVER, INTERACTION, PhaseConfig, phase_config
from hexsep.separation.physics import NOMINAL_P_BCP, NOMINAL_P_BE, lever_arm_gain, skew
from hexsep.separation.replay import replay
from hexsep.separation.step import initial_separator_state, separator_step
from hexsep.separation.stream import make_record
from hexsep.simulate import Simulate

T_S = 0.05


def wrench_records(contact, wind, p_E=NOMINAL_P_BE, p_A=NOMINAL_P_BCP, n_prio=300, n_cali=100,
                   torque_noise=0.005, seed=0):
    """Records of F = contact + wind, tau = p_E x contact + p_A x wind + noise, (n, 3) each;
    the first n_prio samples are hover, the next n_cali calibration, the rest interaction."""
    rng = np.random.default_rng(seed)
    n = len(contact)
    F = contact + wind
    tau = np.cross(p_E, contact) + np.cross(p_A, wind) + torque_noise * rng.standard_normal((n, 3))
    phases = [HOVER] * n_prio + [CALIBRATION] * n_cali + [INTERACTION] * (n - n_prio - n_cali)
    return [make_record(k * T_S, phases[k], np.r_[tau[k], F[k]], np.full(6, 760.0),
                        np.array([1.0, 0, 0, 0]), np.zeros(3), np.zeros(3)) for k in range(n)]


def gusty_wind(n, seed=1, mean=(1.5, 0.4, -0.2), std=(0.3, 0.3, 0.15)):
    """A mean wind force plus independent Gaussian fluctuations per axis [N]."""
    rng = np.random.default_rng(seed)
    return np.asarray(mean) + np.asarray(std) * rng.standard_normal((n, 3))


def push(n, start):
    """A contact force [N]: normal 3 N into the wall (+y) with a square step, and friction-like
    x and z parts that slide sinusoidally; zero before ``start``."""
    t = np.arange(n) * T_S
    c = np.column_stack([0.8 * np.sin(2 * np.pi * 0.3 * t), 3.0 + np.sign(np.sin(0.7 * t)),
                         0.5 * np.cos(2 * np.pi * 0.2 * t)])
    c[:start] = 0.0
    return c


N, START = 1000, 300
ACROSS = [0, 2]  # across r = p_BE - p_BCp = 0.4 m along y: the observable components


def rms(e):
    return np.sqrt(np.mean(e**2, axis=0))


@pytest.mark.parametrize("method", ["lever_arm", "kalman"])
def test_a_pure_contact_is_recovered(method):
    wind = gusty_wind(N, std=(0.02, 0.02, 0.02))  # nearly still air, a constant mean
    contact = push(N, START)
    _, inte, aero = run_records(method, wrench_records(contact, wind))
    inter = slice(START + 100, N)
    err = rms(inte[inter] - contact[inter])
    assert np.all(err < 0.03), err
    np.testing.assert_allclose(aero[inter].mean(axis=0), wind.mean(axis=0), atol=0.03)


@pytest.mark.parametrize("method", ["lever_arm", "kalman"])
def test_pure_wind_gives_no_contact_across_the_rod_and_the_hover_baseline_along_it(method):
    wind = gusty_wind(N)
    records = wrench_records(np.zeros((N, 3)), wind)
    _, inte, _ = run_records(method, records)
    inter = slice(START + 100, N)
    # Across r the torque says "no contact": a small fraction of the wind's fluctuation.
    assert np.all(rms(inte[inter][:, ACROSS]) < 0.1 * np.array([0.3, 0.15])), rms(inte[inter])
    # Along r (y) nothing is observable: lever_arm gives the deviation from the hover mean;
    # kalman's detector ends the contact (the estimate stays small), so it gives 0 there.
    baseline = wind[inter, 1] - wind[:START, 1].mean()
    if method == "lever_arm":
        assert rms(inte[inter, 1] - baseline) < 0.1 * 0.3
    else:
        assert rms(inte[inter, 1]) < rms(baseline)


@pytest.mark.parametrize("method", ["lever_arm", "kalman"])
def test_contact_and_wind_beat_the_hover_baseline_across_the_rod(method):
    wind, contact = gusty_wind(N), push(N, START)
    records = wrench_records(contact, wind)
    _, inte, _ = run_records(method, records)
    _, base, _ = run_records("hover_baseline", records)
    inter = slice(START + 100, N)
    err, err_base = rms(inte[inter] - contact[inter]), rms(base[inter] - contact[inter])
    assert np.all(err[ACROSS] < 0.1 * err_base[ACROSS]), (err, err_base)
    assert err[1] < 1.05 * err_base[1]  # the normal: the hover baseline's, no worse


@pytest.mark.parametrize("method", ["lever_arm", "kalman"])
def test_a_contact_point_and_centre_of_pressure_off_by_3_cm_degrade_gracefully(method):
    wind, contact = gusty_wind(N), push(N, START)
    off = np.array([0.03, 0.0, -0.03])
    records = wrench_records(contact, wind, p_E=NOMINAL_P_BE + off,
                             p_A=NOMINAL_P_BCP + np.array([0.03, 0.03, 0.03]))
    _, inte, _ = run_records(method, records)
    _, base, _ = run_records("hover_baseline", records)
    inter = slice(START + 100, N)
    err, err_base = rms(inte[inter] - contact[inter]), rms(base[inter] - contact[inter])
    # The tip's offset turns the normal push into a torque the model reads as friction:
    # |off_x| / |r| = 0.03 / 0.4 of it (by hand: off x (0, F_n, 0) = F_n (0.03, 0, 0.03));
    # the hover fit absorbs the centre of pressure's offset.
    bound = 0.03 / 0.4 * np.sqrt(np.mean(contact[inter, 1] ** 2))
    assert np.all(err[ACROSS] < 1.1 * bound + 0.05), (err, bound)
    assert err[1] < 1.05 * err_base[1]
    # The centre of pressure off alone: still far better than the hover baseline.
    records = wrench_records(contact, wind, p_A=NOMINAL_P_BCP + np.array([0.03, 0.03, 0.03]))
    _, inte, _ = run_records(method, records)
    err = rms(inte[inter] - contact[inter])
    assert np.all(err[ACROSS] < 0.2 * err_base[ACROSS]), (err, err_base)


def test_lever_arm_gain_inverts_the_lever_arm_relation_across_the_rod():
    """By hand: with no torque noise the MAP is exact across r = p_E - p_A."""
    p_E, p_A = np.array([0.0, 0.5, 0.0]), np.array([0.0, 0.1, 0.0])
    L = lever_arm_gain(p_E, p_A, np.eye(3), 1e-12 * np.eye(3))
    F_c, dF_a = np.array([0.7, 2.0, -0.4]), np.array([0.3, 0.0, 0.2])
    d = np.r_[np.cross(p_E, F_c) + np.cross(p_A, dF_a), F_c + dF_a]
    # F_cx = (-tau_z - 0.1 F_x) / 0.4 and F_cz = (tau_x - 0.1 F_z) / 0.4 (notes §1).
    tau, F = d[:3], d[3:]
    np.testing.assert_allclose((L @ d)[[0, 2]],
                               [(-tau[2] - 0.1 * F[0]) / 0.4, (tau[0] - 0.1 * F[2]) / 0.4],
                               atol=1e-9)
    assert (L @ d)[1] == pytest.approx(F[1])  # along r: all of dF_y (air at its hover mean)


def test_filter_bank_holds_the_air_in_contact_and_follows_it_when_free():
    n, stop = 800, 600
    wind = np.tile([1.0, 0.5, 0.0], (n, 1)) + 0.01 * np.random.default_rng(3).standard_normal(
        (n, 3))
    wind[650:] += [0.3, 0.0, 0.0]  # the air changes after the contact
    contact = np.zeros((n, 3))
    contact[300:stop, 1] = 3.0
    _, inte, _ = run_records("filter_bank", wrench_records(contact, wind))
    hover_lp = wind[:300].mean(axis=0)
    np.testing.assert_allclose(inte[400:stop], (contact + wind)[400:stop] - hover_lp, atol=0.05)
    # Free after 10 quiet samples: zero interaction from then on.
    assert np.all(inte[stop + 10:] == 0.0)
    assert np.all(inte[stop:stop + 9, 1] < 0.1)


def test_kalman_nis_is_within_its_chi_square_band_on_a_matched_model():
    rng = np.random.default_rng(7)
    n, phi = 4000, 0.9
    Sigma = np.diag([0.09, 0.09, 0.02])
    H = np.block([[skew([0, 0.1, 0]), skew([0, 0.5, 0])], [np.eye(3), np.eye(3)]])
    R = np.diag([1e-4, 1e-4, 1e-4, 1e-4, 1e-4, 1e-4])
    A = np.eye(6)
    A[:3, :3] *= phi
    Q = np.zeros((6, 6))
    Q[:3, :3] = (1 - phi**2) * Sigma
    Q[3:, 3:] = 0.04 * np.eye(3)
    x_true = np.zeros(6)
    x, P = np.zeros(6), np.diag([0.09, 0.09, 0.02, 1.0, 1.0, 1.0])
    x_true = rng.multivariate_normal(x, P)
    nis = []
    for _ in range(n):
        x_true = A @ x_true + rng.multivariate_normal(np.zeros(6), Q)
        z = H @ x_true + rng.multivariate_normal(np.zeros(6), R)
        x, P, value, _ = kalman_step(x, P, z, A, Q, H, R)
        nis.append(value)
    lo, hi = chi2.ppf([0.005, 0.995], 6 * n) / n
    assert lo < np.mean(nis) < hi, (lo, np.mean(nis), hi)


def _nis_band(samples, confidence=0.99):
    """(lo, hi): where the mean of ``samples`` NIS values of a consistent 6-D filter falls
    with ``confidence``: their sum is chi-square with 6 * samples degrees of freedom."""
    tail = (1.0 - confidence) / 2.0
    lo, hi = chi2.ppf([tail, 1.0 - tail], 6 * samples) / samples
    return lo, hi


def matched_records(seed=0, n_prio=2000, n_cali=100, n_inte=2000, phi=0.8, s=0.3,
                    torque_std=0.01):
    """(records, contact) drawn from the kalman filter's own model: an isotropic Gauss-Markov
    air (lag-1 correlation phi, std s per axis) acting at NOMINAL_P_BCP, a contact that is a
    random walk of 1 N per sample per axis (CONTACT_ON) from a N(0, 10^2) start
    (CONTACT_PRIOR_STD) acting at NOMINAL_P_BE, torque noise torque_std, force noise 1 mN
    (FORCE_FLOOR). The hover window estimates s, phi and R_tau; nothing else is told."""
    rng = np.random.default_rng(seed)
    n = n_prio + n_cali + n_inte
    air = np.zeros((n, 3))
    air[0] = s * rng.standard_normal(3)
    for k in range(1, n):
        air[k] = phi * air[k - 1] + s * np.sqrt(1 - phi**2) * rng.standard_normal(3)
    contact = np.zeros((n, 3))
    contact[n_prio + n_cali:] = 10.0 * rng.standard_normal(3) + np.cumsum(
        rng.standard_normal((n_inte, 3)), axis=0)
    F0 = np.array([1.5, 0.4, -0.2])
    F = F0 + air + contact + 1e-3 * rng.standard_normal((n, 3))
    tau = (np.cross(NOMINAL_P_BCP, F0 + air) + np.cross(NOMINAL_P_BE, contact)
           + torque_std * rng.standard_normal((n, 3)))
    phases = [HOVER] * n_prio + [CALIBRATION] * n_cali + [INTERACTION] * n_inte
    return [make_record(k * T_S, phases[k], np.r_[tau[k], F[k]], np.full(6, 760.0),
                        np.array([1.0, 0, 0, 0]), np.zeros(3), np.zeros(3))
            for k in range(n)], contact


def test_kalman_on_its_own_model_is_consistent_and_finds_the_air_memory():
    """On data drawn from the filter's model the reported mean NIS is a chi-square(6) mean:
    inside its 99 % band for 2000 samples, [5.80, 6.20] (measured 6.05 on seed 0; 9 of seeds
    0-9 inside, the hover estimates of s and R_tau widen the spread a little). A filter whose
    S is off by 5 % either way is outside. phi from the hover is the drawn 0.8 within its
    sampling error (about sqrt((1 - phi^2) / (3 n)) = 0.008, 3 axes pooled: 0.02 is 2.5
    sigma; measured 0.795 to 0.811 on seeds 0-9)."""
    records, _ = matched_records()
    state, _, _ = run_records("kalman", records)
    d = state.method.fit.to_dict()
    assert d["samples"] == d["contact_samples"] == 2000  # the walk never looks released
    lo, hi = _nis_band(d["samples"])
    assert lo < d["mean_nis"] < hi, (lo, d["mean_nis"], hi)
    assert d["phi"] == pytest.approx(0.8, abs=0.02)


def test_kalman_reports_its_nis_and_the_air_memory():
    # Isotropic white air, as the filter models it; the contact's random walk (1 N per sample)
    # is larger than this push's changes (a square step and slow sinuses), so the NIS is
    # below the consistent filter's band (a conservative filter; measured 3.33 over 600).
    records = wrench_records(push(N, START), gusty_wind(N, std=(0.3, 0.3, 0.3)))
    state, _, _ = run_records("kalman", records)
    d = state.method.fit.to_dict()
    assert d["samples"] == N - START - 100 and 0.0 <= d["phi"] < 0.2  # white air: no memory
    lo, _ = _nis_band(d["samples"])
    assert 0.0 < d["mean_nis"] < lo, (d["mean_nis"], lo)


@pytest.mark.parametrize("method", ["lever_arm", "kalman"])
def test_an_unknown_contact_point_is_a_named_error(method):
    from hexsep.separation.model import EstimatorParams

    with pytest.raises(ValueError, match=r"p_BE \(the contact point\) must be 3 finite"):
        make_estimator(method, model=EstimatorParams(p_BE=[0.0, np.nan, 0.0]))
    with pytest.raises(ValueError, match=r"p_BCp \(the centre of pressure\)"):
        make_estimator(method, model=EstimatorParams(p_BCp=[0.0, 0.1]))


@pytest.mark.parametrize("method", ["lever_arm", "filter_bank", "kalman"])
def test_a_missing_torque_is_recorded_and_passed_through(method):
    records = wrench_records(push(N, START), gusty_wind(N))
    r = records[500]
    records[500] = type(r)(**{**r.__dict__, "tau": None})
    state, inte, aero = run_records(method, records)
    assert state.bad_samples == 1 and "missing tau" in state.events[0]
    np.testing.assert_array_equal(inte[500], r.F)
    assert np.all(aero[500] == 0) and state.failures == 0


def test_a_log_without_the_torque_is_a_named_error_offline():
    records = wrench_records(push(60, 30), gusty_wind(60))
    series = {"t": [r.t for r in records], "F_obse": [r.F for r in records],
              "rotor_speeds": [r.rotor_speeds for r in records],
              "q_WB": [r.q_WB for r in records], "w_B": [r.w_B for r in records],
              "v_B": [r.v_B for r in records]}
    with pytest.raises(SeparationError, match="tau_obse"):
        replay(series, "lever_arm", seed=0, config=PhaseConfig(hover_start=0.0,
                                                               calibration_samples=10))


# aero_model ------------------------------------------------------------------------------

def plant_model():
    """The exact model of the default plant (the unit tests check the methods' maths on data
    made with the plant's functions; the benchmark's headline uses the mismatched one)."""
    from hexsep.scenario import Scenario, believed_model

    return believed_model(Scenario(), exact=True)


def test_the_vectorised_power_model_is_the_sensors():
    from hexsep.params import AeroParams, HexarotorParams
    from hexsep.physics.rotor_power import profile_power_coefficient, rotor_power
    from hexsep.separation.aero_model import PowerModel

    hexarotor, aero = HexarotorParams(), AeroParams()
    model = PowerModel(plant_model())
    rng = np.random.default_rng(4)
    k_p = profile_power_coefficient(hexarotor.thrust_ratio, hexarotor.moment_ratio,
                                    aero.air_density, aero.rotor_radius)
    for _ in range(20):
        v, w, speeds = rng.uniform(-4, 4, 3), rng.uniform(-0.5, 0.5, 3), rng.uniform(600, 800, 6)
        hubs = v + np.cross(model.positions, w)
        expected = [rotor_power(s, h, n, thrust_ratio=hexarotor.thrust_ratio,
                                k_z=aero.rotor_inflow_drag, air_density=aero.air_density,
                                rotor_radius=aero.rotor_radius, k_p=k_p,
                                induced_power_factor=aero.induced_power_factor, offset=o)
                    for s, h, n, o in zip(speeds, hubs, model.axes, aero.power_offset,
                                          strict=True)]
        np.testing.assert_allclose(model.powers(v[None], w, speeds)[0], expected, rtol=1e-9)


def airspeed_records(v_wind_W, contact, power_noise=0.5, seed=5, n_prio=300, n_cali=100):
    """Records of a hovering body in a steady wind (W) with the nominal drag and power models
    (the plant's own functions), a contact at the tip, and telemetry noise [W]."""
    from hexsep.params import AeroParams, HexarotorParams
    from hexsep.physics.aerodynamics import aerodynamic_wrench, make_aero_model
    from hexsep.physics.rotor_power import profile_power_coefficient, rotor_power

    hexarotor, aero = HexarotorParams(), AeroParams()
    drag = make_aero_model(aero, hexarotor)
    from hexsep.separation.aero_model import PowerModel
    geometry = PowerModel(plant_model())
    k_p = profile_power_coefficient(hexarotor.thrust_ratio, hexarotor.moment_ratio,
                                    aero.air_density, aero.rotor_radius)
    rng = np.random.default_rng(seed)
    n = len(contact)
    phases = [HOVER] * n_prio + [CALIBRATION] * n_cali + [INTERACTION] * (n - n_prio - n_cali)
    records, F_aero = [], []
    for k in range(n):
        speeds = 700.0 + 5.0 * rng.standard_normal(6)
        v_rel = np.asarray(v_wind_W[k], float)  # level attitude, body at rest
        wrench = np.array(aerodynamic_wrench(drag, v_rel, np.zeros(3), speeds))
        power = np.array([rotor_power(s, v_rel, a, thrust_ratio=hexarotor.thrust_ratio,
                                      k_z=aero.rotor_inflow_drag, air_density=aero.air_density,
                                      rotor_radius=aero.rotor_radius, k_p=k_p,
                                      induced_power_factor=aero.induced_power_factor,
                                      offset=o)
                          for s, a, o in zip(speeds, geometry.axes, aero.power_offset,
                                             strict=True)])
        power = power + power_noise * rng.standard_normal(6)
        F = wrench[3:] + contact[k] + 0.01 * rng.standard_normal(3)
        tau = wrench[:3] + np.cross(NOMINAL_P_BE, contact[k])
        records.append(make_record(k * T_S, phases[k], np.r_[tau, F], speeds,
                                   np.array([1.0, 0, 0, 0]), np.zeros(3), np.zeros(3), power))
        F_aero.append(wrench[3:])
    return records, np.array(F_aero)


def test_aero_model_finds_a_changing_wind_from_the_power_and_removes_its_drag():
    n = 900
    wind = np.tile([1.3, 1.3, 0.0], (n, 1))
    wind[600:] = [0.0, 2.5, 0.0]  # the wind turns into the wall during the contact
    contact = push(n, 300)
    records, F_aero = airspeed_records(wind, contact)
    state, inte, _ = run_records("aero_model", records, model=plant_model())
    assert state.failures == 0 and state.bad_samples == 0
    v_w = state.method.fit.v_w
    np.testing.assert_allclose(v_w, [0.0, 2.5, 0.0], atol=0.4)  # one sample: 0.2 m/s noise
    late = slice(750, n)  # 7.5 s after the turn
    err = rms(inte[late] - contact[late])
    _, base, _ = run_records("hover_baseline", records)
    err_base = rms(base[late] - contact[late])
    # The drag change along the wall normal (unobservable in the wrench) is found by the power.
    assert err[1] < 0.3 * err_base[1], (err, err_base)


def test_aero_model_tracks_the_logged_wind_of_the_drake_plant():
    """On the Drake plant, not on data made by aero_model's own functions: gust_45 (mean wind
    1.9 m/s at 45 deg, the airspeed drag and the power telemetry of the plant's blocks, 0.5 W
    noise) shortened (hover and sinus 1 of 5 s, a 3 s calibration: the fit at 17.7 s) with its
    3 m/s 1-cosine gust moved to 27 s, 5 s into sinus 2 as in the full scenario (42 s). The
    method is replayed sample by sample (separator_step, as the loop) and its wind estimate
    v_w compared with the logged v_wind_W, the wind field at the body (the truth).
    Steady wind (17.7 to 27 s): RMS error per axis under 0.35 m/s, a quarter of the 1.34 m/s
    per horizontal axis an estimate of zero would miss (measured 0.07 / 0.14 / 0.08 m/s with the
    wind bank; 0.25 / 0.18 / 0.09 m/s with the single 0.05 m/s-per-sample walk it replaced).
    The gust: the estimate along the gust direction follows the true one (correlation over
    26-33 s above 0.8, measured 0.99, best at a lag of 2 samples; the single walk gave 0.90
    and lagged 0.5 to 1 s) and reaches 80 % of its 4.9 m/s peak (measured 5.0 m/s; 4.7 with
    the single walk), which a filter that does not move, or moves the wrong way, fails."""
    scenario = LoadScenario("gust_45", overrides=[
        "{duration: 33.0}", "{separation: {method: aero_model, calibration_duration: 3.0}}",
        "{trajectory: {hover_duration: 5.0, sinus1_duration: 5.0}}",
        "{wind: {gusts: [{start: 27.0, length: 1.5, hold: 1.0, peak: [2.1213, 2.1213, 0.0]}]}}"])
    s = Simulate(scenario, plots=False).series
    from hexsep.scenario import believed_model

    # the filter's maths on the plant it models: the exact model (with the default mismatch
    # the per-rotor offsets move the wind by metres per second; aero_ident learns them)
    estimator = make_estimator("aero_model", seed=scenario.seed,
                               model=believed_model(scenario, exact=True))
    config = phase_config(scenario)
    state = initial_separator_state(estimator)
    wrench = np.hstack([s["tau_obse"], s["F_obse"]])
    t, truth = s["t"], s["v_wind_W"]
    v_hat = np.full((len(t), 3), np.nan)
    for k in range(len(t)):
        state, _, _ = separator_step(config, estimator, state, t[k], wrench[k],
                                     s["rotor_speeds"][k], s["q_WB"][k], s["w_B"][k],
                                     s["v_B"][k], s["rotor_power"][k])
        if state.stream.method.fit is not None:
            v_hat[k] = state.stream.method.fit.v_w
    fitted = np.isfinite(v_hat[:, 0])
    assert 17.0 < t[fitted][0] < 18.5
    steady = fitted & (t < 27.0)
    assert steady.sum() > 150
    np.testing.assert_allclose(truth[steady] - [1.3435, 1.3435, 0.0], 0.0, atol=1e-3)
    err = rms(v_hat[steady] - truth[steady])
    assert np.all(err < 0.35), err
    gust = (t >= 26.0) & (t <= 33.0)
    along = np.array([1.0, 1.0, 0.0]) / np.sqrt(2.0)
    est, true = v_hat[gust] @ along, truth[gust] @ along
    assert true.max() == pytest.approx(1.9 + 3.0, abs=0.01)
    assert np.corrcoef(est, true)[0, 1] > 0.8
    assert est.max() > 0.8 * true.max(), (est.max(), true.max())


def test_aero_model_passes_a_missing_power_through():
    records, _ = airspeed_records(np.tile([1.0, 1.0, 0.0], (500, 1)), push(500, 300))
    r = records[450]
    records[450] = type(r)(**{**r.__dict__, "rotor_power": None})
    state, inte, _ = run_records("aero_model", records, model=plant_model())
    assert state.bad_samples == 1 and "missing rotor_power" in state.events[0]
    np.testing.assert_array_equal(inte[450], r.F)


@pytest.mark.parametrize("name", ["wind_20", "gust_30_cop"])
def test_the_held_out_scenarios_load_and_are_not_in_the_default_set(name):
    from pathlib import Path

    from hexsep.scenario import LoadScenario
    from hexsep.studies.compare.run import DEFAULT_SCENARIOS

    path = Path(__file__).resolve().parents[1] / "scenarios_heldout" / f"{name}.yaml"
    scenario = LoadScenario(filename=path)
    assert scenario.name == name and name not in DEFAULT_SCENARIOS
    assert not (Path(__file__).resolve().parents[1] / "scenarios" / f"{name}.yaml").exists()
