"""Tribology laws against closed forms: modified Andrade, scar geometry, friction, criterion."""

import numpy as np
import pytest

from benchtwin.errors import BenchtwinError, DataFileError, InputError
from benchtwin.library.tribology import (BallOnPlane, CriterionParameters, CylinderOnPlane,
                                         Materials, ModifiedAndrade, boundary_friction,
                                         criterion_for_depth, four_ball_contact,
                                         log_criterion_gradient, scar_from_diameters,
                                         sommerfeld_number, volumetric_wear_criterion)
from benchtwin.library.tribology._checks import Where

# ---------------------------------------------------------------- viscosity


def test_andrade_two_points_is_arrhenius():
    """c = 0: mu1 / mu2 = exp(b (1/T1 - 1/T2)) and the law passes through both points."""
    T, mu = [293.15, 353.15], [4.0e-3, 1.5e-3]
    law = ModifiedAndrade.from_points(T, mu)
    assert law.c == 0.0
    np.testing.assert_allclose(law.viscosity(T), mu, rtol=1e-13)
    T3 = 320.0
    expected = mu[0] * np.exp(law.b * (1 / T3 - 1 / T[0]))
    assert law.viscosity(T3) == pytest.approx(expected, rel=1e-13)


def test_modified_andrade_three_points_recovers_constants():
    """Three exact points of exp(a + b/(T - c)) give back a, b, c (closed-form fit)."""
    truth = ModifiedAndrade(a=-10.8, b=1200.0, c=66.0)
    T = np.array([293.15, 313.15, 373.15])
    law = ModifiedAndrade.from_points(T, truth.viscosity(T))
    assert (law.a, law.b, law.c) == pytest.approx((truth.a, truth.b, truth.c), rel=1e-9)
    Tt = np.linspace(280.0, 420.0, 15)
    np.testing.assert_allclose(law.viscosity(Tt), truth.viscosity(Tt), rtol=1e-9)


def test_modified_andrade_water_vogel_constants_match_published_viscosity():
    """Vogel constants of water (2.414e-5 Pa.s, 247.8 K, 140 K) against handbook values
    (CRC Handbook: 1.0016 mPa.s at 20 C, 0.2818 mPa.s at 100 C); the fit is 1-2 % good."""
    law = ModifiedAndrade.from_vogel10(A=2.414e-5, B=247.8, C=140.0)
    assert law.viscosity(293.15) == pytest.approx(1.0016e-3, rel=2e-3)
    assert law.viscosity(373.15) == pytest.approx(0.2818e-3, rel=2e-2)


def test_andrade_rejects_bad_inputs():
    law = ModifiedAndrade(a=-10.8, b=1200.0, c=66.0)
    with pytest.raises(InputError, match="temperature"):
        law.viscosity(60.0)            # below the shift c
    with pytest.raises(InputError, match="temperature"):
        law.viscosity(np.nan)
    with pytest.raises(InputError, match="constant b"):
        ModifiedAndrade(a=-10.0, b=-5.0)
    with pytest.raises(InputError, match="increase"):
        ModifiedAndrade.from_points([300.0, 350.0], [1e-3, 2e-3])


# ---------------------------------------------------------------- geometry


@pytest.mark.parametrize("D,d", [(6e-3, 400e-6), (12.7e-3, 650e-6), (6e-3, 5.9e-3)])
def test_ball_cap_closed_forms(D, d):
    """Depth from width and back; cap volume equals the integral of the disc areas."""
    ball = BallOnPlane(D)
    h = ball.depth(d)
    R = D / 2
    assert (R - h) ** 2 + (d / 2) ** 2 == pytest.approx(R ** 2, rel=1e-12)   # Pythagoras
    assert ball.width(h) == pytest.approx(d, rel=1e-10)
    z = np.linspace(R - h, R, 20001)                                         # slices of the cap
    V_num = np.trapezoid(np.pi * (R ** 2 - z ** 2), z)
    assert ball.volume(h) == pytest.approx(V_num, rel=1e-7)
    assert ball.gap(h) == h


def test_ball_small_scar_limits():
    """h -> d^2 / (8 R) and V -> pi d^4 / (64 R) as d / D -> 0."""
    ball = BallOnPlane(12.7e-3)
    d = 50e-6
    assert ball.depth(d) == pytest.approx(d ** 2 / (8 * ball.R), rel=1e-4)
    assert ball.volume(ball.depth(d)) == pytest.approx(np.pi * d ** 4 / (64 * ball.R), rel=1e-4)


def test_cylinder_segment_volume():
    """Segment area R^2 acos(1 - h/R) - (R - h) sqrt(h(2R - h)): half disc at h = R,
    numerical integral of the chord elsewhere."""
    p = CylinderOnPlane(8e-3, length=10e-3, clearance=2e-6)
    assert p.volume(p.R) == pytest.approx(np.pi * p.R ** 2 / 2 * p.L, rel=1e-12)
    h = 3e-6
    y = np.linspace(p.R - h, p.R, 200001)
    area = np.trapezoid(2 * np.sqrt(np.maximum(p.R ** 2 - y ** 2, 0.0)), y)
    assert p.volume(h) == pytest.approx(area * p.L, rel=1e-6)
    assert p.gap(h) == pytest.approx(2e-6 + h, rel=1e-15)
    assert p.contact_area(h) == pytest.approx(p.width(h) * p.L)


def test_scar_from_diameters_tilt_and_ellipse():
    """Face on (90 deg) a round scar is the cap; tilt foreshortens d_min by sin(tilt);
    the width is the equal-area diameter sqrt(d_1 d_2)."""
    D = 6e-3
    s = scar_from_diameters(D, 400e-6, 400e-6)
    ball = BallOnPlane(D)
    assert s.depth == pytest.approx(ball.depth(400e-6), rel=1e-14)
    assert s.volume == pytest.approx(ball.volume(ball.depth(400e-6)), rel=1e-14)
    a = np.radians(50.0)
    s = scar_from_diameters(D, 430e-6, 380e-6 * np.sin(a), a)
    assert s.d_2 == pytest.approx(380e-6, rel=1e-12)
    assert s.width == pytest.approx(np.sqrt(430e-6 * 380e-6), rel=1e-12)
    assert s.area == pytest.approx(np.pi * 430e-6 * 380e-6 / 4, rel=1e-12)   # ellipse area


def test_four_ball_kinematics():
    """ASTM D4172: 12.7 mm balls at 1200 rpm slide at 0.46 m/s; each lower ball carries
    W / (3 cos 35.26 deg) = 0.408 W."""
    N, v = four_ball_contact(392.0, 1200.0)
    assert v == pytest.approx(0.46, abs=0.005)
    assert N == pytest.approx(392.0 / (3 * np.cos(np.arcsin(1 / np.sqrt(3)))), rel=1e-12)


def test_geometry_errors_name_quantity_and_row():
    where = Where(labels=(10, 11, 12))
    with pytest.raises(InputError, match=r"row 12: largest scar diameter d_max = 0.007 m is "
                                         r"larger than the ball"):
        scar_from_diameters(6e-3, [4e-4, 4e-4, 7e-3], [3e-4, 3e-4, 3e-4], where=where)
    with pytest.raises(DataFileError, match=r"lab.csv:4: .*smallest scar diameter .* > 0"):
        scar_from_diameters(6e-3, [4e-4, 4e-4], [3e-4, -1e-4],
                            where=Where(labels=(3, 4), path="lab.csv"))
    with pytest.raises(InputError, match="swap"):
        scar_from_diameters(6e-3, 3e-4, 4e-4)
    with pytest.raises(InputError, match="tilt"):
        scar_from_diameters(6e-3, 4e-4, 3e-4, tilt=np.radians(120))
    with pytest.raises(InputError, match="ball diameter"):
        BallOnPlane(-6e-3)
    with pytest.raises(InputError, match="scar width .* <= 0.006"):
        BallOnPlane(6e-3).depth(7e-3)
    with pytest.raises(InputError, match="not a finite number"):
        BallOnPlane(6e-3).depth(np.nan)
    # every error is a benchtwin error with a code and a ValueError
    with pytest.raises(ValueError):
        CylinderOnPlane(8e-3, length=-1.0, clearance=0.0)


# ---------------------------------------------------------------- friction and criterion


def test_sommerfeld_and_boundary_friction():
    """So = mu v / (H h) exp(k_A A + k_S S); f_b = f_dry / (1 + k_So So)."""
    So = sommerfeld_number(2e-3, 0.2, 7.5e9, 4e-6, 2.0, 0.1, k_A=0.3, k_S=5.0)
    assert So == pytest.approx(2e-3 * 0.2 / (7.5e9 * 4e-6) * np.exp(0.6 + 0.5), rel=1e-14)
    assert boundary_friction(0.6, 0.0, 1e8) == 0.6                      # no film: dry
    assert boundary_friction(0.6, 1e-8, 1e8) == pytest.approx(0.3)      # k So = 1: half
    assert boundary_friction(0.6, 1.0, 1e8) < 1e-7                      # full film
    with pytest.raises(InputError, match="sliding speed"):
        sommerfeld_number(2e-3, -0.2, 7.5e9, 4e-6)
    with pytest.raises(InputError, match="sulfur"):
        sommerfeld_number(2e-3, 0.2, 7.5e9, 4e-6, 0.0, 120.0)


def test_criterion_impulse_ratio_and_gradient():
    """Vw = rho V v / (f N t) through the geometry; d ln Vw / d params against finite differences."""
    mat = Materials(density=7800.0, hardness=7.5e9, f_dry=0.6)
    ball = BallOnPlane(6e-3)
    h = ball.depth(400e-6)
    kw = dict(load=3.0, speed=0.15, duration=3600.0, viscosity=2.2e-3, acidity=1.5,
              sulfur=0.2, materials=mat)
    x = np.array([8.0, 0.3, 4.0])
    Vw = criterion_for_depth(ball, h, params=CriterionParameters.from_vector(x), **kw)
    So = sommerfeld_number(2.2e-3, 0.15, 7.5e9, h, 1.5, 0.2, k_A=0.3, k_S=4.0)
    f = 0.6 / (1 + 1e8 * So)
    assert Vw == pytest.approx(7800 * ball.volume(h) * 0.15 / (f * 3.0 * 3600.0), rel=1e-13)
    assert volumetric_wear_criterion(7800.0, 1.0, 1.0, 1.0, 1.0, 1.0) == 7800.0
    g = log_criterion_gradient(So, 1.5, 0.2, 1e8)[0]
    for j in range(3):
        e = np.zeros(3)
        e[j] = 1e-6
        lo = criterion_for_depth(ball, h, params=CriterionParameters.from_vector(x - e), **kw)
        hi = criterion_for_depth(ball, h, params=CriterionParameters.from_vector(x + e), **kw)
        assert g[j] == pytest.approx((np.log(hi) - np.log(lo)) / 2e-6, rel=1e-6)


def test_materials_and_criterion_inputs_checked():
    with pytest.raises(InputError, match="hardness"):
        Materials(density=7800.0, hardness=0.0, f_dry=0.6)
    mat = Materials(density=7800.0, hardness=7.5e9, f_dry=0.6)
    with pytest.raises(InputError, match="load must be > 0 N, got -3 N"):
        criterion_for_depth(BallOnPlane(6e-3), 5e-6, load=-3.0, speed=0.1, duration=10.0,
                            viscosity=2e-3, acidity=0, sulfur=0, materials=mat,
                            params=CriterionParameters(8.0, 0.0, 0.0))
    with pytest.raises(BenchtwinError, match="duration"):
        criterion_for_depth(BallOnPlane(6e-3), 5e-6, load=3.0, speed=0.1, duration=-10.0,
                            viscosity=2e-3, acidity=0, sulfur=0, materials=mat,
                            params=CriterionParameters(8.0, 0.0, 0.0))
