"""Every name in bipedlab.joints.__all__ imports (a lesson from mink)."""

import bipedlab.joints as joints


def test_all_names_import():
    for name in joints.__all__:
        assert getattr(joints, name) is not None, name
