"""The public API of bipedlab.posture imports as advertised."""

import bipedlab.posture as posture


def test_all_names_exist():
    missing = [name for name in posture.__all__ if not hasattr(posture, name)]
    assert not missing


def test_experiments_are_registered():
    from bipedlab import experiments

    assert {"ch4-scara", "ch4-analysis", "ch4-walk"} <= set(experiments.names())
