"""A stream sent straight to a backend's calls probe (bypassing ``litmus probe``'s own check) is held to the
oracle's limits: a list bomb is refused in one line as a result with status "error", never a hang that the
worker's timeout would turn into a timeout verdict, and the streams after it in the batch still run.
conformance/backends/stream_feedback.py's ``check_stream`` and ``stream_counts``; real Mesa (osmesa-llvmpipe).
"""

from __future__ import annotations

import pytest

from conformance.backends import open_backend
from conformance.backends.stream_feedback import stream_counts
from oracle.calls import Call, CallStream, call
from oracle.glstate import MAX_LIST_NESTING, StreamLimitError


def list_bomb(new_list_mode: str = "GL_COMPILE") -> CallStream:
    """List k calls list k + 1 twice, 64 deep; the last list draws a point: 2^63 points, were it expanded."""
    calls: list[Call] = []
    for k in range(1, MAX_LIST_NESTING):
        calls += [call("glNewList", k, new_list_mode), call("glCallList", k + 1), call("glCallList", k + 1),
                  call("glEndList")]
    calls += [call("glNewList", MAX_LIST_NESTING, new_list_mode), call("glBegin", "GL_POINTS"),
              call("glVertex3f", 0.0, 0.0, 0.0), call("glEnd"), call("glEndList"), call("glCallList", 1),
              call("glGetError")]
    return CallStream(tuple(calls), name="list bomb")


HEALTHY = CallStream((call("glBegin", "GL_TRIANGLES"), call("glVertex3f", -0.5, -0.5, 0.0),
                      call("glVertex3f", 0.5, -0.5, 0.0), call("glVertex3f", 0.0, 0.5, 0.0), call("glEnd"),
                      call("glGetError")), name="one triangle")


def test_stream_counts_refuses_a_list_bomb_without_expanding_it() -> None:
    with pytest.raises(StreamLimitError, match="call stream too large: its display lists would have it execute"):
        stream_counts(list_bomb())
    assert stream_counts(HEALTHY) == (3, 1)


def test_a_list_bomb_sent_straight_to_a_backend_is_refused_in_one_line() -> None:
    with open_backend("osmesa-llvmpipe", timeout_s=120) as gl:  # a hang would come back as a timeout verdict
        bomb, after = gl.calls([list_bomb(), HEALTHY])
    assert bomb.status == "error", (bomb.status, bomb.detail)
    assert "\n" not in bomb.detail and len(bomb.detail) < 400, bomb.detail
    assert "call stream too large" in bomb.detail and "MAX_EXECUTED_CALLS" in bomb.detail, bomb.detail
    assert after.status == "ok" and after.state["draws"] == 1 and len(after.colors) == 3, after.detail
    assert "isolation" not in after.detail, after.detail  # the refused bomb never touched the context


def test_a_bomb_whose_glnewlist_calls_gl_rejects_runs() -> None:
    """glNewList with an invalid mode makes no list (GL_INVALID_ENUM), so nothing expands: not refused."""
    stream = list_bomb("0x9999")
    assert stream_counts(stream) == (1, 1)  # the last "list"'s point, drawn once at the top level
    with open_backend("osmesa-llvmpipe", timeout_s=120) as gl:
        (result,) = gl.calls([stream])
    assert result.status == "ok", result.detail
    assert result.state["draws"] == 1
    assert {e["error"] for e in result.gl_errors} >= {"GL_INVALID_ENUM", "GL_INVALID_OPERATION"}, result.gl_errors
