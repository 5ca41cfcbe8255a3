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
