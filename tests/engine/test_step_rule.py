"""The step rule of the pseudo-arclength continuation (``ContinuationSettings.next_step``),
against its definition: unchanged right after a failed attempt, 2x after at most half
the fast-iteration count, 1.5x after at most that count, else unchanged; the sign kept
and ``ds_max`` respected."""
import pytest

from gfb_casadi.continuation.settings import CHORD_FAST, NEWTON_FAST, ContinuationSettings


@pytest.mark.parametrize("chord, fast", [(True, CHORD_FAST), (False, NEWTON_FAST)])
def test_next_step(chord, fast):
    st = ContinuationSettings(free="p", ds_max=10.0, chord=chord)
    assert st.next_step(1.0, fast // 2, 0) == 2.0
    assert st.next_step(1.0, fast // 2 + 1, 0) == 1.5
    assert st.next_step(1.0, fast, 0) == 1.5
    assert st.next_step(1.0, fast + 1, 0) == 1.0
    assert st.next_step(1.0, 1, 1) == 1.0          # right after a halving: no growth
    assert st.next_step(-1.0, 1, 0) == -2.0        # a branch followed downwards
    assert st.next_step(8.0, 1, 0) == 10.0         # at most ds_max
    assert st.next_step(-8.0, 1, 0) == -10.0
