"""verify/linkages/family_proof.py: the symbolic Dijksman-family identity (slow: about 30 s)."""

import pytest

from kinecert.verify.linkages.family_proof import prove_dijksman_family


@pytest.mark.slow
def test_dijksman_family_norm_vanishes_symbolically():
    result = prove_dijksman_family()
    assert result.identities_hold and result.norm_is_zero and result.proved
    assert result.depth == 2
