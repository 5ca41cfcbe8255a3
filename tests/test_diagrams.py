"""The closed loop wiring against the thesis block diagram (Fig. 1.3, SPEC §1); its renderer."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
from pydrake.systems.framework import Diagram
from pydrake.systems.primitives import ConstantVectorSource, Multiplexer
from required_tools import needs_tool

from hexsep.diagram import MakeClosedLoop
from hexsep.scenario import LoadScenario

RENDER_SCRIPT = Path(__file__).resolve().parents[1] / "scripts" / "render_diagrams.py"
NAMED_BLOCKS = [
    "trajectory", "controller", "hexarotor", "wind", "observer", "separator", "interaction_sensor",
]

# (source system, output port) -> (destination system, input port): the arrows of Fig. 1.3.
THESIS_ARROWS = [
    # The set point passes the force loop's shift (zero with force_control.feedback: none).
    (("trajectory", "p_WD"), ("set_point", "u0")),
    (("force_controller", "p_WD_offset"), ("set_point", "u1")),
    (("set_point", "sum"), ("controller", "p_WD")),
    (("trajectory", "F_push_d"), ("force_controller", "F_push_d")),
    (("trajectory", "v_WD"), ("controller", "v_WD")),
    (("controller", "rotor_speed_command"), ("hexarotor", "rotor_speed_command")),
    # The vehicle's computer reads what it senses (ideal sensors: the same values).
    (("hexarotor", "state"), ("sensors", "plant_state")),
    (("hexarotor", "rotor_speeds"), ("sensors", "rotor_speeds")),
    (("sensors", "state"), ("controller", "plant_state")),
    (("sensors", "state"), ("observer", "plant_state")),
    (("sensors", "rotor_speeds"), ("observer", "rotor_speeds")),
    (("wind", "generalized_force"), ("hexarotor", "external_generalized_force")),
    (("observer", "wrench_hat"), ("separator", "wrench_hat")),
    (("sensors", "rotor_speeds"), ("separator", "rotor_speeds")),
    (("sensors", "state"), ("separator", "plant_state")),
    (("hexarotor", "contact_wrench_W"), ("oracle", "contact_wrench_W")),
    (("wind", "F_aero_W"), ("oracle", "F_aero_W")),
    (("hexarotor", "state"), ("oracle", "plant_state")),
    (("hexarotor", "contact_results"), ("interaction_sensor", "contact_results")),
    (("hexarotor", "state"), ("interaction_sensor", "plant_state")),
]


def named_connections(diagram: Diagram) -> dict[tuple[str, str], tuple[str, str]]:
    """{(destination system, input port): (source system, output port)}, all by name.

    ``Diagram.connection_map()`` keys are ``(System, InputPortIndex)``; an ``InputPortIndex``
    compares equal to an int but does not hash like one, so look-ups go through names.
    """
    return {
        (dest.get_name(), dest.get_input_port(i).get_name()):
            (src.get_name(), src.get_output_port(j).get_name())
        for (dest, i), (src, j) in diagram.connection_map().items()
    }


@pytest.fixture(scope="module")
def diagram() -> Diagram:
    return MakeClosedLoop(LoadScenario("wind_45")).diagram


@pytest.fixture(scope="module")
def feedforward_diagram() -> Diagram:
    scenario = LoadScenario("wind_45", overrides=["{controller: {feedforward: true}}"])
    return MakeClosedLoop(scenario).diagram


def test_named_blocks_exist(diagram):
    names = {system.get_name() for system in diagram.GetSystems()}
    assert set(NAMED_BLOCKS) <= names


@pytest.mark.parametrize(
    ("source", "destination"), THESIS_ARROWS,
    ids=[f"{s[0]}.{s[1]}->{d[0]}.{d[1]}" for s, d in THESIS_ARROWS],
)
def test_thesis_arrow_is_wired(diagram, source, destination):
    assert named_connections(diagram).get(destination) == source


def test_without_feedforward_the_controller_feedforward_is_unconnected(diagram):
    assert LoadScenario("wind_45").controller.feedforward is False
    assert ("controller", "feedforward_wrench") not in named_connections(diagram)
    separator_readers = {
        dest for (dest, _), (src, _) in named_connections(diagram).items() if src == "separator"
    }
    assert separator_readers and all(name.startswith("log_") for name in separator_readers)


def readers(diagram: Diagram, system: str) -> set[str]:
    return {dest for (dest, _), (src, _) in named_connections(diagram).items() if src == system}


def test_the_contact_sensor_is_read_only_by_its_log_and_the_truth_feedback(diagram):
    """ContactResults (tens of us a call) stays off the per-step path: the oracle reads the
    plant's generalized contact forces, the thesis wind enters as a generalized force, and
    with the tether disabled no spatial-force input is there to be evaluated."""
    assert readers(diagram, "interaction_sensor") == {"log_signals"}
    truth = MakeClosedLoop(LoadScenario(
        "wind_45", overrides=["{force_control: {feedback: truth}}"])).diagram
    assert readers(truth, "interaction_sensor") == {"log_signals", "force_controller"}
    assert readers(diagram, "tether") == {"oracle", "log_signals"}
    hexarotor = diagram.GetSubsystemByName("hexarotor")
    assert not hexarotor.HasInputPort("external_spatial_force")


def test_feedforward_routes_F_aero_hat_into_the_controller(feedforward_diagram):
    connections = named_connections(feedforward_diagram)
    for source, destination in THESIS_ARROWS:
        assert connections[destination] == source
    mux_name, mux_output = connections[("controller", "feedforward_wrench")]
    mux = feedforward_diagram.GetSubsystemByName(mux_name)
    assert isinstance(mux, Multiplexer)
    assert mux.GetOutputPort(mux_output).size() == 6
    assert mux.num_input_ports() == 2
    # The wrench is [tau; F]: zero torque first, the separated aerodynamic force second.
    torque_name, _ = connections[(mux_name, mux.get_input_port(0).get_name())]
    assert isinstance(feedforward_diagram.GetSubsystemByName(torque_name), ConstantVectorSource)
    assert connections[(mux_name, mux.get_input_port(1).get_name())] == ("separator", "F_aero_hat")


def run_render_script(*args: str, env: dict | None = None) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, str(RENDER_SCRIPT), *args],
        capture_output=True, text=True, timeout=120, env=env,
    )


@needs_tool(shutil.which("dot") is not None,
            "Graphviz 'dot' is not installed (Debian: apt-get install graphviz)")
def test_render_script_writes_dot_and_svg(tmp_path):
    result = run_render_script("--out", str(tmp_path))
    assert result.returncode == 0, result.stderr
    for stem in ["closed_loop", "closed_loop_detailed"]:
        dot_text = (tmp_path / f"{stem}.dot").read_text()
        svg_text = (tmp_path / f"{stem}.svg").read_text()
        assert dot_text.startswith("digraph")
        assert "<svg" in svg_text
        for block in NAMED_BLOCKS:
            assert f"name={block}\n" in dot_text, f"{block} missing from {stem}.dot"
    detailed = (tmp_path / "closed_loop_detailed.dot").read_text()
    for inner in ["name=plant\n", "name=scene_graph\n", "name=rotors\n", "name=propeller\n"]:
        assert inner in detailed
        assert inner not in (tmp_path / "closed_loop.dot").read_text()


def test_render_script_reports_missing_dot(tmp_path):
    env = dict(os.environ, PATH=str(tmp_path))
    result = run_render_script("--out", str(tmp_path / "out"), env=env)
    assert result.returncode == 2
    assert "dot" in result.stderr and "graphviz" in result.stderr
    assert not (tmp_path / "out").exists()
