"""The voltage limit of a drive (bipedlab.actuators.voltage_limit): the law and its two inversions."""

from __future__ import annotations

import numpy as np
import pytest

from bipedlab.actuators.voltage_limit import current_range_a, speed_limit_rad_s, voltage_need_v

# the CubeMars AK10-9 V2.0 row's DC-equivalent (modules.csv): R_ll, k_e, L_ll, pole pairs
AK10 = dict(resistance_ohm=0.195, back_emf_v_s_rad=0.16167, inductance_h=181e-6, pole_pairs=21.0)


def test_without_reactance_the_law_is_the_dc_line():
    r, k = 0.195, 0.16167
    w = np.array([0.0, 100.0, 250.0, -80.0])
    terms = dict(resistance_ohm=r, back_emf_v_s_rad=k)
    assert voltage_need_v(10.0, w, **terms) == pytest.approx(np.abs(r * 10.0 + k * w), rel=1e-12)
    lo, hi = current_range_a(48.0, w, **terms)
    assert hi == pytest.approx((48.0 - k * w) / r, rel=1e-12) and lo == pytest.approx((-48.0 - k * w) / r, rel=1e-12)
    assert speed_limit_rad_s(20.0, 48.0, **terms) == pytest.approx((48.0 - r * 20.0) / k, rel=1e-12)
    # a pole-pair count without an inductance, or an inductance without pole pairs, adds nothing
    assert voltage_need_v(10.0, 200.0, inductance_h=181e-6, **terms) == voltage_need_v(10.0, 200.0, pole_pairs=21, **terms)


def test_the_reactive_voltage_is_the_d_axis_term_and_it_lowers_the_current_at_speed():
    i, w = 36.5, 200.0
    x = 21 * w * 181e-6
    assert voltage_need_v(i, w, **AK10) == pytest.approx(np.hypot(0.195 * i + 0.16167 * w, x * i), rel=1e-12)
    _, hi = current_range_a(48.0, w, **AK10)
    _, hi_dc = current_range_a(48.0, w, resistance_ohm=0.195, back_emf_v_s_rad=0.16167)
    assert hi < 0.75 * hi_dc  # at 200 rad/s of motor the reactance (0.76 Ohm) is four times R: the current falls by a third
    assert speed_limit_rad_s(i, 48.0, **AK10) < 0.85 * speed_limit_rad_s(i, 48.0, resistance_ohm=0.195, back_emf_v_s_rad=0.16167)


def test_the_inversions_are_roots_of_the_law_seeded_random_drives():
    rng = np.random.default_rng(17)
    for _ in range(200):
        terms = dict(resistance_ohm=rng.uniform(0.05, 5.0), back_emf_v_s_rad=rng.uniform(0.01, 0.5),
                     inductance_h=rng.uniform(0.0, 1e-3), pole_pairs=float(rng.integers(0, 30)))
        v = rng.uniform(6.0, 60.0)
        w = rng.uniform(-1.2, 1.2) * v / terms["back_emf_v_s_rad"]
        lo, hi = current_range_a(v, w, **terms)
        assert lo <= hi
        if hi > lo:  # some current is held (else both are the current of the least voltage)
            assert voltage_need_v(np.array([lo, hi]), w, **terms) == pytest.approx([v, v], rel=1e-9)
            inside = np.linspace(lo, hi, 7)[1:-1]
            assert np.all(voltage_need_v(inside, w, **terms) < v)
        i = rng.uniform(0.0, 0.95) * v / terms["resistance_ohm"]
        w_max = speed_limit_rad_s(i, v, **terms)
        assert w_max >= 0 and voltage_need_v(i, w_max, **terms) == pytest.approx(v, rel=1e-9)
        assert current_range_a(v, w_max, **terms)[1] == pytest.approx(i, rel=1e-7, abs=1e-9)


def test_a_current_the_resistance_alone_cannot_pass_has_no_speed():
    assert speed_limit_rad_s(300.0, 48.0, **AK10) < 0  # R i = 58.5 V > 48 V
