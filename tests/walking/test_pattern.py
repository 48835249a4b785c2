"""The pattern generator: footprints, lines a-d, continuity, bad parameters."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from bipedlab.exceptions import ConfigError
from bipedlab.walking import lipm
from bipedlab.walking.params import WalkParams
from bipedlab.walking.pattern import PatternGenerator, Phase, Side
from bipedlab.walking.trajectories import Hermite, LipmArc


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
        ({"n_steps": 0}, "steps", r"in \[1, 1000\]"),
        ({"n_steps": 1001}, "steps", r"in \[1, 1000\]"),
        ({"absorption_s": float("nan")}, "absorption_s", r"finite"),
        ({"absorption_s": float("inf")}, "absorption_s", r"finite"),
        ({"k": float("nan")}, "k", r"finite"),
        ({"stand_s": float("nan")}, "stand_s", r"finite"),
        ({"zmp_gain": float("inf")}, "zmp_gain", r"finite"),
        ({"zmp_gain": -1.0}, "zmp_gain", r">= 0"),
    ],
)
def test_bad_parameters_name_the_parameter_and_range(kw, field, text):
    with pytest.raises(ConfigError, match=text) as err:
        WalkParams(**kw)
    assert err.value.field == field


@settings(max_examples=40, deadline=None)
@given(st.lists(st.floats(-1.0, 1.0), min_size=8, max_size=8), st.floats(0.05, 3.0), st.floats(0.01, 0.99))
def test_hermite_end_conditions_and_derivatives(vals, T, s):
    """The cubic (power basis, evaluated every tick) meets its end states; v and a are its derivatives."""
    p0, v0, p1, v1 = (np.array(vals[i : i + 2]) for i in range(0, 8, 2))
    h = Hermite(p0, v0, p1, v1, T)
    for t, (p, v) in ((0.0, (p0, v0)), (T, (p1, v1))):
        pt, vt, _ = h.at(t)
        assert np.allclose(pt, p, atol=1e-12) and np.allclose(vt, v, atol=1e-12)
    t, dt = s * T, 1e-5 * T
    (pm, vm, _), (pc, vc, ac), (pp, vp, _) = h.at(max(t - dt, 0.0)), h.at(t), h.at(min(t + dt, T))
    span = min(t + dt, T) - max(t - dt, 0.0)
    assert np.allclose((pp - pm) / span, vc, atol=1e-6 * (1 + np.abs(vc).max()))
    assert np.allclose((vp - vm) / span, ac, atol=1e-5 * (1 + np.abs(ac).max() + np.abs(vc).max() / T))
    # the textbook Hermite basis
    h00, h10, h01, h11 = 2 * s**3 - 3 * s**2 + 1, s**3 - 2 * s**2 + s, -2 * s**3 + 3 * s**2, s**3 - s**2
    assert np.allclose(pc, h00 * p0 + h10 * T * v0 + h01 * p1 + h11 * T * v1, atol=1e-12)


@settings(max_examples=30, deadline=None)
@given(st.floats(-0.1, 0.1), st.floats(-0.3, 0.3), st.floats(-0.05, 0.05), st.floats(0.0, 1.0))
def test_lipm_arc_is_the_analytic_solution(p0, v0, p_sf, t):
    """LipmArc (cached constants) equals lipm.state (5.11)-(5.12) and has the pendulum's acceleration (5.9)."""
    gam = lipm.gamma(0.86)
    arc = LipmArc(np.array([p0, -p0]), np.array([v0, 0.5 * v0]), np.array([p_sf, 0.05]), gam, 1.0)
    p, v, a = arc.at(t)
    pe, ve = lipm.state(t, arc.p0, arc.v0, arc.p_sf, gam)
    assert np.allclose(p, pe, atol=1e-14) and np.allclose(v, ve, atol=1e-14)
    assert np.allclose(a, gam**2 * (p - arc.p_sf), atol=1e-13)
