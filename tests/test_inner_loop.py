"""The autopilot's inner loop: a first-order lag of the commanded torque, in the block."""

import math

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator

from hexsep.params import HexarotorParams
from hexsep.physics.allocation import hexarotor_allocation, hover_rotor_speeds
from hexsep.physics.inner_loop import (
    first_order_alpha,
    speeds_from_wrench,
    wrench_from_speeds,
)
from hexsep.systems.inner_loop import InnerLoop

H = HexarotorParams()
M = hexarotor_allocation(H)
PERIOD = 0.0025


def test_alpha_is_the_exact_discretisation():
    # After k steps of a unit step, 1 - (1 - alpha)^k = 1 - exp(-omega k T).
    alpha = first_order_alpha(200.0, PERIOD)
    assert 1 - (1 - alpha) ** 40 == pytest.approx(1 - math.exp(-200.0 * 40 * PERIOD))


@pytest.mark.parametrize("channels", ["torque", "wrench"])
def test_step_in_the_torque_command_rises_as_one_minus_exp(channels):
    w0 = hover_rotor_speeds(H)
    block = InnerLoop(M_model=M, bandwidth=80.0, channels=channels, period=PERIOD,
                      w_min=H.rotor_speed_min, w_max=H.rotor_speed_max, w_initial=w0)
    context = block.CreateDefaultContext()
    W0 = wrench_from_speeds(M, w0)
    step = np.array([0.2, -0.1, 0.05, 0.5, 0.0, 0.0])  # torque and a force step
    command = speeds_from_wrench(np.linalg.inv(M), W0 + step, 0.0, 2000.0)
    block.get_input_port().FixValue(context, command)
    simulator = Simulator(block, context)
    k = 20
    simulator.AdvanceTo((k - 0.5) * PERIOD)  # k updates, at 0, T, ..., (k - 1) T
    W = wrench_from_speeds(M, block.get_output_port().Eval(context))
    lag = 1 - math.exp(-80.0 * k * PERIOD)
    np.testing.assert_allclose(W[:3] - W0[:3], lag * step[:3], rtol=1e-6, atol=1e-9)
    force = lag * step[3:] if channels == "wrench" else step[3:]
    np.testing.assert_allclose(W[3:] - W0[3:], force, rtol=1e-6, atol=1e-9)


class _SteppedCommand:
    """A controller stand-in: its rotor-speed command is discrete state updated every
    ``PERIOD`` at offset 0 (as the outer controller's), switching to ``after`` at update
    ``k_step``."""

    def __new__(cls, before, after, k_step):
        from pydrake.systems.framework import LeafSystem

        class SteppedCommand(LeafSystem):
            def __init__(self):
                super().__init__()
                state = self.DeclareDiscreteState(np.asarray(before, float))
                self._count = self.DeclareDiscreteState(1)

                def update(context, discrete_state):
                    k = context.get_discrete_state(self._count).get_value()[0]
                    discrete_state.set_value(self._count, [k + 1])
                    discrete_state.set_value(state, after if k + 1 >= k_step else before)

                self.DeclarePeriodicDiscreteUpdateEvent(PERIOD, 0.0, update)
                self.DeclareStateOutputPort("rotor_speed_command", state)

        return SteppedCommand()


@pytest.mark.parametrize("channels", ["torque", "wrench"])
def test_the_rotors_get_the_command_in_the_period_the_controller_issues_it(channels):
    """Behind a controller whose output changes at its update k T, the inner loop's output
    over (k T, (k + 1) T) carries the new force (torque channels: passed through) and the
    first lag step of the torque, tau_k = tau_0 + alpha (tau_cmd - tau_0): no period's
    delay between the command and the rotors."""
    from pydrake.systems.framework import DiagramBuilder

    w0 = hover_rotor_speeds(H)
    W0 = wrench_from_speeds(M, w0)
    step = np.array([0.2, -0.1, 0.05, 0.5, 0.0, -0.3])
    command = speeds_from_wrench(np.linalg.inv(M), W0 + step, 0.0, 2000.0)
    k_step = 8
    builder = DiagramBuilder()
    source = builder.AddSystem(_SteppedCommand(w0, command, k_step))
    block = builder.AddSystem(InnerLoop(
        M_model=M, bandwidth=80.0, channels=channels, period=PERIOD,
        w_min=H.rotor_speed_min, w_max=H.rotor_speed_max, w_initial=w0))
    builder.Connect(source.get_output_port(), block.get_input_port())
    diagram = builder.Build()
    simulator = Simulator(diagram)
    context = simulator.get_mutable_context()
    alpha = first_order_alpha(80.0, PERIOD)
    # The controller's update at t = (k_step - 1) T is its k_step-th: the new command holds
    # from just after that instant.
    t_new = (k_step - 1) * PERIOD
    simulator.AdvanceTo(t_new - 0.5 * PERIOD)
    W = wrench_from_speeds(M, block.get_output_port().Eval(block.GetMyContextFromRoot(context)))
    np.testing.assert_allclose(W, W0, atol=1e-9)  # before the step: the hover wrench
    for j in range(3):  # the periods after the step: the lag's j-th step, no delay
        simulator.AdvanceTo(t_new + (j + 0.5) * PERIOD)
        W = wrench_from_speeds(M, block.get_output_port().Eval(
            block.GetMyContextFromRoot(context)))
        lag = 1 - (1 - alpha) ** (j + 1)
        np.testing.assert_allclose(W[:3] - W0[:3], lag * step[:3], rtol=1e-6, atol=1e-9)
        force = lag * step[3:] if channels == "wrench" else step[3:]
        np.testing.assert_allclose(W[3:] - W0[3:], force, rtol=1e-6, atol=1e-9)
