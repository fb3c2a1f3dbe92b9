"""GL 2.1's fixed-function lighting subset as a state machine over a call stream, one module per GL state area
as Mesa's src/mesa/main lays them out: ``execute(stream)`` (machine.py) runs a stream from GL's initial state
and returns every draw with the state it was lit under, every query's value and every error GL must record;
``shade_draw`` lights a draw.

- machine.py: the dispatch, display lists and the stream limits;
- core.py, state.py, types.py: the machine's common part, the state it keeps, what it reports;
- light.py and params.py: glLight*, glLightModel*, glMaterial*, glColorMaterial, the current colour and normal;
- transform.py and matrix.py: matrix modes, loads, products and stacks, glViewport;
- enable.py: glEnable / glDisable and the modes beside them; depth.py: the depth buffer's state;
- draw.py and varray.py: glBegin / glEnd, the client arrays and the draws that read them;
- get.py and errors.py: the queries and GL's error flags; unmodelled.py: what litmus does not model;
- draw_scene.py: a draw's state as the Scene it is lit under, and its shading;
- variant.py: what a model of an implementation has the machine draw instead of GL 2.1's draws.
"""

from oracle.glstate.machine import (
    MAX_EXECUTED_CALLS,
    MAX_LIST_NESTING,
    MAX_STREAM_CALLS,
    Draw,
    Execution,
    Machine,
    StreamLimitError,
    check_limits,
    execute,
    executed_calls,
    shade_draw,
)
from oracle.glstate.variant import DrawVariant

__all__ = ["MAX_EXECUTED_CALLS", "MAX_LIST_NESTING", "MAX_STREAM_CALLS", "Draw", "DrawVariant", "Execution",
           "Machine", "StreamLimitError", "check_limits", "execute", "executed_calls", "shade_draw"]
