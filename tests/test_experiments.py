"""The thesis's experiments (Table 5.1): scenarios, bad input, a short closed loop, Meshcat."""

import math

import numpy as np
import pytest

import hexsep.simulate
from hexsep.cli import main
from hexsep.scenario import LoadScenario

EXPERIMENTS = ["exp1", "exp2", "exp3", "exp4", "exp5"]


@pytest.fixture
def nothing_built(monkeypatch):
    def refuse(*args, **kwargs):
        raise AssertionError("a closed loop was built for bad input")

    monkeypatch.setattr(hexsep.simulate, "MakeClosedLoop", refuse)


def test_the_scenarios_are_table_5_1():
    table = {"exp1": (False, False), "exp2": (True, False), "exp3": (False, True),
             "exp4": (True, True), "exp5": (True, True)}
    for name, (fan, screen) in table.items():
        s = LoadScenario(name)
        assert (s.fan.enabled, s.wall_air.enabled and s.wall_air.reflection > 0) == \
            (fan, screen), name
        assert s.tether.enabled and s.inner_loop.enabled, name  # cable, Pixhawk loop
        assert s.trajectory.kind == "experiment"
        assert (s.trajectory.slide_amplitude > 0) == (name == "exp5")


@pytest.mark.parametrize("override, expected", [
    ("{fan: {enabled: true, position: [0.0, 5.1, 1.0]}}",
     ["fan.position", "inside the wall", "allowed: position[1] < 4.8"]),
    ("{fan: {enabled: true, position: [2.0, 4.4, 1.0]}}",
     ["fan.position", "behind the fan", "axial distance -2", "allowed"]),
    ("{fan: {enabled: true, diameter: -0.4}}", ["fan.diameter", "> 0", "-0.4"]),
    ("{fan: {enabled: true, outlet_speed: -3.0}}", ["fan.outlet_speed", ">= 0", "-3"]),
    ("{wall_air: {enabled: true, min_distance: 0.05}}",
     ["wall_air.min_distance", "0.05", "rotor radius", ">= 0.116"]),
    ("{inner_loop: {enabled: true, bandwidth: 0.0}}", ["inner_loop.bandwidth", "> 0", "0.0"]),
    ("{inner_loop: {enabled: true, bandwidth: -5.0}}", ["inner_loop.bandwidth", "-5"]),
    ("{trajectory: {kind: manual}}", ["trajectory.kind", "thesis, experiment", "'manual'"]),
    ("{fan: {enabled: true}, wind: {enabled: true}}", ["wind.model", "'airspeed'"]),
])
def test_bad_experiment_input_exits_2_with_one_line(tmp_path, capsys, nothing_built,
                                                    override, expected):
    code = main(["simulate", "--scenario", "exp1", "--out", str(tmp_path / "out"), "--quiet",
                 "--no-record", "--no-plots", "--duration", "0.2", "--set", override])
    assert code == 2
    lines = [line for line in capsys.readouterr().err.splitlines() if line.strip()]
    assert len(lines) == 1 and lines[0].startswith("error: "), lines
    for text in expected:
        assert text in lines[0], lines[0]
    assert not (tmp_path / "out").exists()


def test_the_fan_blows_at_the_hovering_body_as_its_jet_says():
    """exp2 at the end of the take-off: the air along the jet (+x) at the centre of pressure
    is the round jet's law there, u_c(x) = min(u_0, B u_0 D / x) times the Gaussian
    exp(-ln 2 (r / r_1/2)^2), plus the axial fluctuation I u_c exp(-ln 2 (r / 2 r_1/2)^2) n_a
    with n_a read from the fan's noise process at that instant (the lateral components are
    across the axis), to rounding; and the drag it makes pushes along the jet."""
    from pydrake.systems.analysis import Simulator

    from hexsep.diagram import MakeClosedLoop
    from hexsep.physics.aerodynamics import body_pose_W

    s = LoadScenario("exp2", overrides=["{duration: 9.0}"])
    loop = MakeClosedLoop(s)
    simulator = Simulator(loop.diagram)
    loop.SeedContext(simulator.get_mutable_context())
    simulator.AdvanceTo(9.0)
    context = simulator.get_context()
    plant = loop.subsystem("hexarotor")
    x = plant.GetOutputPort("state").Eval(plant.GetMyContextFromRoot(context))
    air = loop.subsystem("local_air")
    v_points = air.GetOutputPort("v_wind_points_W").Eval(
        air.GetMyContextFromRoot(context)).reshape(7, 3)
    noise = air.GetSubsystemByName("jet_noise")
    n = noise.get_output_port().Eval(noise.GetMyContextFromRoot(context))
    R, p = body_pose_W(x)
    p_cp = p + R @ np.asarray(s.aero.p_BCp, float)
    f = s.fan
    axial = p_cp[0] - f.position[0]
    radial = math.hypot(p_cp[1] - f.position[1], p_cp[2] - f.position[2])
    assert axial > 5.8 * f.diameter  # past the potential core: the 1 / x law
    u_c = 5.8 * f.outlet_speed * f.diameter / axial
    half = 0.094 * axial
    mean = u_c * 2.0 ** (-(radial / half) ** 2)
    expected = mean + 0.25 * u_c * 2.0 ** (-(radial / (2 * half)) ** 2) * n[0]
    assert v_points[0, 0] == pytest.approx(expected, rel=1e-9)
    assert mean > 3.0  # the law's own size at the hover point: about 3.7 m/s
    wind = loop.subsystem("wind")
    F = wind.GetOutputPort("F_aero_W").Eval(wind.GetMyContextFromRoot(context))
    assert F[0] > 0.5  # newtons along the jet


def test_exp4_s_hover_near_the_screen_feels_its_suction_and_thrust_change_by_their_laws():
    """exp4 in its hover 0.7 m from the wall (9 s, the fan's turbulence off so that the
    sampled air is steady): the wall's part of the loop's own aerodynamic force (the loop's
    block less the same block without the wall's air, on the same inputs) is, rotor by rotor
    from the state and the rotor speeds, the image-sink suction T R^2 / (32 d^2) towards the
    wall plus Cheeseman and Bennett's thrust change (1 / (1 - (R cos phi / 4 d)^2) - 1) T
    along the axis of each rotor whose wake blows at the wall, and it pulls towards the wall
    by a few hundredths of a newton."""
    from pydrake.systems.analysis import Simulator

    from hexsep.diagram import MakeClosedLoop
    from hexsep.physics.aerodynamics import body_pose_W
    from hexsep.physics.allocation import rotor_axes, rotor_positions
    from hexsep.systems.aerodynamics import AerodynamicWrench

    s = LoadScenario("exp4", overrides=["{duration: 9.1, fan: {turbulence_intensity: 0.0}}"])
    loop = MakeClosedLoop(s)
    simulator = Simulator(loop.diagram)
    loop.SeedContext(simulator.get_mutable_context())
    period, offset = s.aero.local_sample_period, 0.5 * s.plant.time_step
    t_sample = offset + round((9.0 - offset) / period) * period
    simulator.AdvanceTo(t_sample)
    simulator.AdvanceTo(t_sample + 1e-7)
    wind = loop.subsystem("wind")
    wind_context = wind.GetMyContextFromRoot(simulator.get_context())
    F_loop = wind.GetOutputPort("F_aero_W").Eval(wind_context)
    inputs = {name: wind.GetInputPort(name).Eval(wind_context)
              for name in ("plant_state", "rotor_speeds", "v_wind_points_W")}
    no_wall = AerodynamicWrench(aero=s.aero, hexarotor=s.hexarotor, local_air=True,
                                wall_air=None, wall_y=s.wall.position_y,
                                sample_period=period, sample_offset=offset)
    context = no_wall.CreateDefaultContext()
    for name, value in inputs.items():
        no_wall.GetInputPort(name).FixValue(context, value)
    Simulator(no_wall, context).Initialize()  # its initial sample
    F_wall = F_loop - no_wall.GetOutputPort("F_aero_W").Eval(context)

    R_WB, p_WB = body_pose_W(inputs["plant_state"])
    h, a, w = s.hexarotor, s.aero, s.wall_air
    hubs = p_WB + rotor_positions(h.arm_length) @ R_WB.T
    axes = rotor_axes(math.radians(h.tilt_deg)) @ R_WB.T
    d = s.wall.position_y - hubs[:, 1]
    assert np.all((d > w.min_distance) & (d < 0.75 * w.cutoff))  # no clip, no taper
    thrust = h.thrust_ratio * inputs["rotor_speeds"] ** 2
    radius = a.rotor_radius
    expected = np.zeros(3)
    for T, di, n in zip(thrust, d, axes, strict=True):
        expected += T * radius**2 / (32 * di**2) * np.array([0.0, 1.0, 0.0])
        cosine = -n[1]
        if cosine > 0:
            expected += (1 / (1 - (radius * cosine / (4 * di)) ** 2) - 1) * T * n
    # within 1 mN (3 % of the pull): the loop's wrench is held from its last 20 ms sample
    np.testing.assert_allclose(F_wall, expected, atol=1e-3)
    assert expected[1] > 0.03  # newtons towards the wall


def test_meshcat_draws_the_plate_screen_and_fan():
    from pydrake.geometry import Meshcat

    from hexsep.visualization import DrawExperimentScene

    meshcat = Meshcat()
    drawn = DrawExperimentScene(meshcat, LoadScenario("exp4"))
    assert drawn == ["/hexsep/scene/plate", "/hexsep/scene/screen", "/hexsep/scene/fan",
                     "/hexsep/scene/fan_stand"]
    assert all(meshcat.HasPath(path) for path in drawn)
    assert DrawExperimentScene(meshcat, LoadScenario("exp1")) == ["/hexsep/scene/plate"]


@pytest.mark.parametrize("override, field", [
    ("{fan: {diameter: -0.4}}", "fan.diameter"),
    ("{fan: {direction: [0, 0, 0]}}", "fan.direction"),
    ("{wall_air: {reflection: 2}}", "wall_air.reflection"),
    ("{wall_air: {min_distance: -1}}", "wall_air.min_distance"),
    ("{inner_loop: {bandwidth: 0}}", "inner_loop.bandwidth"),
    ("{inner_loop: {channels: foo}}", "inner_loop.channels"),
])
def test_a_disabled_block_s_bad_field_is_refused_too(override, field):
    # The blocks are off by default: a bad value must not wait until someone switches one on.
    from hexsep.errors import ConfigError

    with pytest.raises(ConfigError, match=field.replace(".", r"\.")):
        LoadScenario("wind_45", overrides=[override])
