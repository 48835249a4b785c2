"""The public API imports (every name in ``__all__`` exists)."""

import bipedlab.balance as balance


def test_all_names_exist():
    missing = [n for n in balance.__all__ if not hasattr(balance, n)]
    assert not missing
    assert len(set(balance.__all__)) == len(balance.__all__)
