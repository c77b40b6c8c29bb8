"""A property over the whole pipeline: commands with extreme and malformed numbers, through Session and the simulator.

After each: either refused (or not understood) with the world unchanged, or done with the motion the reply
states, the joints within their limits, the TCP above the table and no NaN anywhere.
"""

from __future__ import annotations

import math
import re
from collections.abc import Iterator

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from nlrp_repl.engine import Session

pytestmark = pytest.mark.slow

MALFORMED = ["nan", "NaN", "inf", "-inf", "1e400", "-1e400", "1e-400", "0x10", "1/0", "1e5", "1e308", "1_000",
             "--5", "5..5", "1.2.3", "½", "10**3", "∞", "0", "-0", "00001", "9" * 30, "1" + "0" * 400]  # fmt: skip
NUMBERS = st.one_of(
    st.sampled_from(MALFORMED),
    st.floats(allow_nan=True, allow_infinity=True).map(repr),
    st.integers(min_value=-(10**400), max_value=10**400).map(str),
    st.floats(min_value=-40, max_value=40, allow_nan=False).map(lambda v: f"{v:.1f}"),  # some that can be done
)
PLAIN = re.compile(r"-?\d+(\.\d+)?")
SCALE = {
    "move forward {x} cm": 0.01,
    "move joint {n} by {x} degrees": 1.0,
    "rotate the gripper {x} degrees": 1.0,
    "move up {x} mm": 0.001,
}
TEMPLATES = [
    "move forward {x} cm",
    "move joint {n} by {x} degrees",
    "rotate the gripper {x} degrees",
    "move up {x} mm",
]


@pytest.fixture(scope="module")
def session(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Session]:
    s = Session(tmp_path_factory.mktemp("lex"), perception="oracle")
    s.world()
    yield s
    s.close()


def _state(session: Session) -> tuple[np.ndarray, np.ndarray]:
    sim = session.robot.sim
    return sim.arm_q(), sim.tcp_pose()[0]


def _finite(obj: object) -> bool:
    if isinstance(obj, float):
        return math.isfinite(obj)
    if isinstance(obj, dict):
        return all(_finite(v) for v in obj.values())
    if isinstance(obj, list | tuple):
        return all(_finite(v) for v in obj)
    return True


@settings(max_examples=30, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(template=st.sampled_from(TEMPLATES), x=NUMBERS, n=st.sampled_from(["1", "4", "6", "7", "9", "0", "99999999999"]))
def test_extreme_numbers_are_refused_or_done_exactly_as_said(session: Session, template: str, x: str, n: str) -> None:
    session.reset()
    q0, tcp0 = _state(session)
    text = template.format(x=x, n=n)
    reply = session.handle(text)
    q1, tcp1 = _state(session)
    robot = session.robot
    assert np.all(np.isfinite(q1)) and np.all(np.isfinite(tcp1)), text
    assert robot.check_world() == [], (text, reply.status, reply.reason)
    if reply.world is not None:
        assert _finite(reply.world), text
    if reply.status in ("refused", "not_understood"):
        assert reply.reason, text
        assert np.allclose(q1, q0, atol=1e-3) and np.allclose(tcp1, tcp0, atol=1e-3), (text, reply.reason)
        return
    assert reply.status == "done", (text, reply.status, reply.reason)
    (clause,) = reply.parse.clauses
    assert clause.path is not None and math.isfinite(clause.path.value), text
    value = clause.path.value
    if clause.level == "joint":
        j = clause.joint - 1 if clause.joint else 0
        assert math.degrees(q1[j] - q0[j]) == pytest.approx(value, abs=1.0), (text, reply.changes)
        assert reply.changes and f"{value:+.1f}°" in reply.changes[0]
    elif clause.event == "Rotate":
        assert reply.changes and f"{value:+.1f}°" in reply.changes[0]
        turned = math.degrees(q1[6] - q0[6])  # the wrist carries most of a turn of the gripper
        assert abs(turned) > 0.5 * abs(value) - 1.0, (text, turned)
    else:
        axis = {"Forward": 0, "Backward": 0, "Up": 2, "Down": 2}[clause.place or ""]
        sign = -1 if clause.place in ("Backward", "Down") else 1
        assert tcp1[axis] - tcp0[axis] == pytest.approx(sign * value, abs=0.005), (text, reply.changes)
    if PLAIN.fullmatch(x):  # a number as people write it: what was done is that number, never a default
        stated = float(x) * SCALE[template]
        if template.startswith("move joint"):
            moved = math.degrees(q1[int(n) - 1] - q0[int(n) - 1])
            assert moved == pytest.approx(stated, abs=1.0), (text, reply.changes)
        elif template.startswith("rotate"):
            assert reply.changes and f"{stated:+.1f}°" in reply.changes[0], (text, reply.changes)
        else:
            axis = 0 if "forward" in template else 2
            assert tcp1[axis] - tcp0[axis] == pytest.approx(stated, abs=0.005), (text, reply.changes)
