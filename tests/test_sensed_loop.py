"""The loop reads what the vehicle senses: wiring, bad input, and a short sensed flight."""

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator

from hexsep.diagram import MakeClosedLoop
from hexsep.errors import ConfigError
from hexsep.scenario import LoadScenario

# The blocks that stand for the vehicle's computer: they may read only sensed signals.
ON_BOARD = ("controller", "observer", "force_controller", "separator")
# The plant's ports that carry its exact motion.
PLANT_TRUTH = ("state", "rotor_speeds", "body_poses", "body_spatial_velocities",
               "body_spatial_accelerations")

SENSED = "{sensors: {ideal: false}}"


def _sources(loop) -> dict[tuple[str, str], tuple[str, str]]:
    """(system, input port) -> (system, output port) of every connection in the diagram."""
    return {(dst.get_name(), dst.get_input_port(i).get_name()):
            (src.get_name(), src.get_output_port(o).get_name())
            for (dst, i), (src, o) in loop.diagram.connection_map().items()}


@pytest.mark.parametrize("kind", ["momentum", "hybrid", "acceleration"])
@pytest.mark.parametrize("sensors", ["ideal", "sensed"])
def test_no_on_board_block_reads_the_plant(kind, sensors):
    overrides = [f"{{observer: {{kind: {kind}}}}}"] + ([SENSED] if sensors == "sensed" else [])
    loop = MakeClosedLoop(LoadScenario("wind_45", overrides=overrides))
    sources = _sources(loop)
    read = {(dst, port): src for (dst, port), src in sources.items() if dst in ON_BOARD}
    assert read, "no on-board block found in the diagram"
    for (dst, port), (src, out) in read.items():
        assert not (src == "hexarotor" and out in PLANT_TRUTH), (dst, port, src, out)
    # The on-board blocks' motion inputs all come from the sensors block.
    for dst in ON_BOARD:
        if (dst, "plant_state") in sources:
            assert sources[(dst, "plant_state")] == ("sensors", "state")
    assert sources[("observer", "rotor_speeds")] == ("sensors", "rotor_speeds")
    if kind != "momentum":
        assert sources[("observer", "accel")] == ("sensors", "accel")


def test_a_block_wired_to_the_plant_is_caught():
    """The check above fails on a loop whose observer reads the plant's state: rebuilt here by
    hand from the same blocks (a wrong wiring, as a regression would make it)."""
    from pydrake.systems.framework import DiagramBuilder

    from hexsep.systems.hexarotor import HexarotorPlant
    from hexsep.systems.wrench_observer import WrenchObserver

    s = LoadScenario("wind_45")
    builder = DiagramBuilder()
    plant = builder.AddNamedSystem("hexarotor", HexarotorPlant(
        params=s.hexarotor, wall=s.wall, plant_config=s.plant, control_period=0.0025,
        external_spatial_force=False))
    observer = builder.AddNamedSystem("observer", WrenchObserver(
        M_model=np.eye(6), mass=1.0, inertia=np.eye(3), gain=[1.0] * 6, period=0.0025))
    builder.Connect(plant.GetOutputPort("state"), observer.GetInputPort("plant_state"))
    builder.Connect(plant.GetOutputPort("rotor_speeds"), observer.GetInputPort("rotor_speeds"))

    class Built:
        diagram = builder.Build()

    sources = _sources(Built)
    assert sources[("observer", "plant_state")] == ("hexarotor", "state")


@pytest.mark.parametrize("snippet, field", [
    ("{sensors: {imu: {accel_noise_density: -1.0}}}", "sensors.imu.accel_noise_density"),
    ("{sensors: {imu: {gyro_bias_walk: 1.0}}}", "sensors.imu.gyro_bias_walk"),
    ("{sensors: {imu: {vibration: .inf}}}", "sensors.imu.vibration"),
    ("{sensors: {imu: {sample_period: 0.0075}}}", "sensors.imu.sample_period"),
    ("{sensors: {imu: {sample_period: 2.0}}}", "sensors.imu.sample_period"),
    ("{sensors: {imu: {accel_cutoff_hz: 0.0}}}", "sensors.imu.accel_cutoff_hz"),
    ("{sensors: {imu: {gyro_cutoff_hz: 150.0}}}", "sensors.imu.gyro_cutoff_hz"),
    ("{sensors: {imu: {p_BS: [0, 0]}}}", "sensors.imu.p_BS"),
    ("{sensors: {imu: {rpy_BS_deg: [0, 0, 400]}}}", "sensors.imu.rpy_BS_deg"),
    ("{sensors: {state_estimate: {latency: 0.002}}}", "sensors.state_estimate.latency"),
    ("{sensors: {state_estimate: {latency: 500.0}}}", "sensors.state_estimate.latency"),
    ("{sensors: {state_estimate: {position_noise: .nan}}}",
     "sensors.state_estimate.position_noise"),
    ("{sensors: {state_estimate: {velocity_noise_time: -0.1}}}",
     "sensors.state_estimate.velocity_noise_time"),
    ("{sensors: {esc: {sample_period: 0.0}}}", "sensors.esc.sample_period"),
    ("{sensors: {esc: {pole_pairs: -1}}}", "sensors.esc.pole_pairs"),
    ("{sensors: {esc: {pole_pairs: 2.5}}}", "sensors.esc.pole_pairs"),
    ("{sensors: {ideal: maybe}}", "sensors.ideal"),
    ("{sensors: {ideal: true, imu: {vibration: -1.0}}}", "sensors.imu.vibration"),
    ("{separation: {sample_period: 0.005}}", "separation.sample_period"),
    ("{separation: {contact_hold: -1.0}}", "separation.contact_hold"),
    ("{separation: {contact_hold: 60.0}}", "separation.contact_hold"),
    ("{observer: {kind: kalman}}", "observer.kind"),
    ("{observer: {acceleration_gain: 0.0}}", "observer.acceleration_gain"),
    ("{observer: {acceleration_gain: 1000.0}}", "observer.acceleration_gain"),
])
def test_bad_sensor_and_observer_fields_are_refused_naming_them(snippet, field):
    with pytest.raises(ConfigError) as error:
        LoadScenario("wind_45", overrides=[SENSED, snippet])
    message = str(error.value)
    assert field in message and "\n" not in message, message


def test_a_sensed_flight_hovers_and_its_state_is_the_truth_with_the_stated_noise():
    """Twelve seconds of wind_45 (take-off, then hover) with the default sensors and the
    hybrid observer: the vehicle flies (the sensed position follows the true one to the noise
    and latency), and in the hover the sensed position differs from the plant's by about the
    stated position noise."""
    s = LoadScenario("wind_45", overrides=[SENSED, "{observer: {kind: hybrid}}",
                                           "{duration: 12.0}"])
    loop = MakeClosedLoop(s)
    simulator = Simulator(loop.diagram)
    context = simulator.get_mutable_context()
    loop.SeedContext(context)
    simulator.AdvanceTo(12.0)
    _, logs = loop.logs(context)
    true, sensed = logs["state"], logs["sensed_state"]
    assert np.all(np.isfinite(sensed))
    error = sensed[4:7] - true[4:7]
    # What the estimate shows at t was measured between latency and latency + sample_period
    # earlier: the error is at most the speed times that, plus the noise (5 sigma).
    e = s.sensors.state_estimate
    stale = e.latency + e.sample_period
    bound = 1.2 * np.abs(true[10:13]) * stale + 5 * e.position_noise
    assert np.all(np.abs(error) <= bound), np.max(np.abs(error) - bound)
    assert np.abs(error).max() > 1e-4  # not the truth
    hovering = np.linalg.norm(true[10:13], axis=0) * stale < 0.3 * e.position_noise
    assert hovering.sum() > 5
    assert np.std(error[:, hovering]) == pytest.approx(e.position_noise, rel=0.5)
    assert not np.array_equal(logs["sensed_rotor_speeds"], logs["rotor_speeds"])


def test_ideal_sensors_take_any_plant_step():
    """An ideal sensor reads at every plant step: its stated rate is not checked against a
    2 ms plant (the speed benchmark's), while the same rate with the sensors in the loop is."""
    step = "{plant: {time_step: 0.002}, controller: {period: 0.002}}"
    LoadScenario("wind_45", overrides=[step])
    with pytest.raises(ConfigError, match="sensors.imu.sample_period"):
        LoadScenario("wind_45", overrides=[step, SENSED])
