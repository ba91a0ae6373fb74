"""Timoshenko shear coefficient by the shear-flow energy method (cadfem/geometry/shear.py) against
the classic form factors."""

from __future__ import annotations

import numpy as np
import pytest

from cadfem.errors import InputError
from cadfem.geometry.rail_profiles import rail_profile
from cadfem.geometry.section import section_properties
from cadfem.geometry.shear import section_widths, shear_coefficient


def test_rectangle_is_five_sixths():
    r = np.array([[-0.05, 0.0], [0.05, 0.0], [0.05, 0.2], [-0.05, 0.2]])
    assert shear_coefficient(r) == pytest.approx(5.0 / 6.0, rel=1e-6)


def test_solid_circle_is_nine_tenths():
    t = np.linspace(0.0, 2.0 * np.pi, 4000, endpoint=False)
    c = np.c_[0.03 * np.cos(t), 0.03 * np.sin(t)]
    assert shear_coefficient(c) == pytest.approx(0.9, rel=1e-5)


def test_thin_walled_i_section_is_about_its_web_share():
    """Flanges 200 x 10 mm, web 10 x 380 mm: the web carries the shear, kappa ~ A_web / A (the
    flanges add a little: within 5 %)."""
    s = np.array([[-0.1, 0], [0.1, 0], [0.1, 0.01], [0.005, 0.01], [0.005, 0.39], [0.1, 0.39], [0.1, 0.4],
                  [-0.1, 0.4], [-0.1, 0.39], [-0.005, 0.39], [-0.005, 0.01], [-0.1, 0.01]])
    web = 0.38 * 0.01 / (0.38 * 0.01 + 2 * 0.2 * 0.01)
    assert shear_coefficient(s) == pytest.approx(web, rel=0.05)


def test_rail_widths_integrate_to_its_exact_area():
    """The widths of the 60E2 outline integrate to the exact (Green's theorem) area; kappa 0.42."""
    prof = rail_profile("60E2")
    pts = prof.outline(2e-4)
    h = (pts[:, 1].max() - pts[:, 1].min()) / 8000
    z = pts[:, 1].min() + (np.arange(8000) + 0.5) * h
    b = section_widths(pts, z)
    # the outline's chords (<= 0.2 mm on arcs) lose ~ chord^2 / (12 R) of area per arc length
    assert np.sum(b) * h == pytest.approx(section_properties(prof.segments).area_m2, rel=1e-5)
    assert b[np.argmin(abs(z - 0.09))] == pytest.approx(0.0165, abs=2e-4)  # the web, 16.5 mm
    assert 0.35 < shear_coefficient(pts) < 0.5


def test_bad_outlines():
    with pytest.raises(InputError, match="counter-clockwise"):
        shear_coefficient(np.array([[0.0, 0.0], [0.0, 1.0], [1.0, 1.0], [1.0, 0.0]]))
    with pytest.raises(InputError, match="shape"):
        shear_coefficient(np.zeros((2, 2)))
