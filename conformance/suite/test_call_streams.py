"""GL is a state machine: random call streams in the orders real programs use, judged call by call.

Each test runs hypothesis's stateful testing (conformance/stream_machine.py) with one feature's rules: the
stream it writes runs on the backend ("calls" probe) and on the oracle's state machine (oracle/glstate/machine.py),
and every draw, query and GL error is compared (conformance/verdict/stream.py). A failure shrinks to the
fewest calls that still fail, printed as C.
"""

from __future__ import annotations

import pytest
from hypothesis import settings
from hypothesis.stateful import run_state_machine_as_test

from conformance.stream_machine import machine_for

STEPS = 30  # rules per stream: enough for state set, drawn, changed and drawn again


def _run(litmus, groups: set[str]) -> None:
    machine = machine_for(litmus.check_stream, groups)
    run_state_machine_as_test(machine, settings=settings(settings(), stateful_step_count=STEPS))


@pytest.mark.call_order
def test_call_order(litmus) -> None:
    _run(litmus, {"order"})


@pytest.mark.matrix_stacks
def test_lights_under_matrix_modes_and_stacks(litmus) -> None:
    _run(litmus, {"matrices"})


@pytest.mark.display_lists
def test_display_lists(litmus) -> None:
    _run(litmus, {"lists", "order"})


@pytest.mark.immediate_mode
def test_immediate_mode_against_arrays(litmus) -> None:
    _run(litmus, {"immediate"})
