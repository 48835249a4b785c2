"""The pattern generator: footprints, lines a-d, continuity, bad parameters."""

from __future__ import annotations

import numpy as np
import pytest

from bipedlab.exceptions import ConfigError
from bipedlab.walking.params import WalkParams
from bipedlab.walking.pattern import PatternGenerator, Phase, Side


def _plan(params: WalkParams):
    pg = PatternGenerator(params)
    segs = [pg.reset(0.0, [0.0, params.d_feet / 2], [0.0, -params.d_feet / 2])]
    queue = list(pg.queue)
    while queue:
        seg = queue.pop(0)
        segs.append(seg)
        p, v, _ = seg.com.at(seg.duration)
        if seg.phase is Phase.DOUBLE:
            queue.insert(0, pg.single(seg.t_end, p, v))
        elif seg.phase is Phase.SINGLE:
            queue[0:0] = pg.land(seg.t_end, p, v, seg.support.other, seg.swing_to)
    return pg, segs


@pytest.mark.parametrize("absorption", [0.0, 0.3, 3.0])
def test_plan_walks_the_steps(absorption):
    params = WalkParams(absorption_s=absorption)
    pg, segs = _plan(params)
    singles = [s for s in segs if s.phase is Phase.SINGLE]
    assert len(singles) == params.n_steps
    assert [s.support for s in singles[:2]] == [Side.LEFT, Side.RIGHT]
    xs = [s.swing_to[0] for s in singles]
    spacing = np.diff(xs)
    assert np.all(spacing > 0.5 * params.d_step) and np.all(spacing < 1.5 * params.d_step)
    assert np.mean(spacing[2:]) == pytest.approx(params.d_step, rel=0.1)
    # continuity of the CoM reference across segments
    for a, b in zip(segs[:-1], segs[1:]):
        assert b.t0 == pytest.approx(a.t_end)
        pa, va, _ = a.com.at(a.duration)
        pb, vb, _ = b.com.at(0.0)
        assert np.allclose(pa, pb, atol=1e-9) and np.allclose(va, vb, atol=1e-9)
    assert segs[-1].phase is Phase.DONE


def test_gcom_stays_between_the_foot_lines_and_crosses_b_c_in_double_support():
    params = WalkParams()
    _, segs = _plan(params)
    for s in segs:
        ys = np.array([s.com.at(t)[0][1] for t in np.linspace(0, s.duration, 50)])
        assert np.all(np.abs(ys) < params.d_feet / 2)
        if s.phase is Phase.SINGLE:
            assert np.all(np.abs(ys) >= params.d_double / 2 - 1e-9)


@pytest.mark.parametrize(
    "kw, field, text",
    [
        ({"k": 1.0}, "k", r"open range \(0, 1\)"),
        ({"k": 0.0}, "k", r"open range \(0, 1\)"),
        ({"d_double": 0.0}, "d_double", r"range \(0, d_feet\)"),
        ({"d_double": 0.12}, "d_double", r"range \(0, d_feet\)"),
        ({"d_step": 0.5}, "d_step", r"leg reach"),
        ({"n_steps": 0}, "steps", r">= 1"),
    ],
)
def test_bad_parameters_name_the_parameter_and_range(kw, field, text):
    with pytest.raises(ConfigError, match=text) as err:
        WalkParams(**kw)
    assert err.value.field == field
