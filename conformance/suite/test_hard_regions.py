"""Stability where methods fail: the same hard regions the oracle is checked in against mpmath (grazing
light, the spot-cone edge, exponents 0 and 128, a half vector near zero, a light at the vertex, extreme
attenuation, tiny normals, the highlight centre). hypothesis's ``target()`` on error / tolerance pushes each
region toward its worst case; vertices within GL's error of an edge are ambiguous, not failures."""

from __future__ import annotations

import pytest
from hypothesis import given
from hypothesis import strategies as st

from conformance.strategies import REGIONS
from oracle.scene import Scene

pytestmark = pytest.mark.hard_regions


@pytest.mark.parametrize("region", sorted(REGIONS))
@given(data=st.data())
def test_hard_region(litmus, region: str, data: st.DataObject) -> None:
    scene: Scene = data.draw(REGIONS[region](), label=region)
    litmus.check(scene)
