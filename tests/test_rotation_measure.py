"""The bushings' small relative rotation (mbs.forces.base.relative_rotation_measures and its
compiled twin in mbs.forces.kernels): the skew part of A_a^T A_b.

Ground-referenced flexible bodies carry linearized marker axes, I + [theta x], which are not
orthonormal. A measure must then still read zero for two markers that turn together, and change
sign exactly when a and b swap; otherwise a stiff joint bushing (1e10 N m/rad, the rail cells of
mbs/track/rail_cells.py) sees a second-order relative rotation and answers with a spurious moment.
"""

from __future__ import annotations

import numpy as np
import pytest

from mbs.bodies.markers import MarkerStates
from mbs.bodies.rotation import skew
from mbs.forces import kernels
from mbs.forces.base import relative_rotation_measures


def _states(axes: np.ndarray, rng: np.random.Generator) -> MarkerStates:
    """Marker states with the given axes (K, 3, 3) and random gradients on W = 4 columns."""
    K, W = axes.shape[0], 4
    ms = MarkerStates.empty(K, W)
    ms.axes[:] = axes
    ms.pos[:] = rng.normal(size=(K, 3))
    ms.Jr[:] = rng.normal(size=ms.Jr.shape)
    ms.Jax[:] = rng.normal(size=ms.Jax.shape)
    return ms


def _eye(n: int) -> np.ndarray:
    return np.tile(np.eye(3), (n, 1, 1))


def _rotation(phi: np.ndarray) -> np.ndarray:
    """Exact rotation matrix of the rotation vector phi (3,)."""
    a = float(np.linalg.norm(phi))
    S = skew(phi / a)
    return np.eye(3) + np.sin(a) * S + (1.0 - np.cos(a)) * S @ S


def test_markers_turning_together_have_no_relative_rotation():
    """Two markers with the same linearized axes I + [theta x] (theta ~ 1e-3 rad): exactly zero
    (one dot product, z_a . y_b, would read -theta_y theta_z ~ 1e-6 rad), both implementations."""
    rng = np.random.default_rng(1)
    theta = np.array([3.5e-3, 1.2e-3, -0.9e-3])
    A = np.eye(3) + skew(theta)
    ms = _states(np.stack([A, A]), rng)
    ia, ib = np.array([0]), np.array([1])
    m = relative_rotation_measures(ms, ia, ib)[0]
    assert np.abs(m).max() <= 1e-18
    mk = kernels.bushing_measures(ms.pos, ms.axes, ms.Jr, ms.Jax, ia, ib, True, _eye(1))[0][:, 3:]
    assert np.abs(mk).max() <= 1e-18
    one_sided = A[:, 2] @ A[:, 1]
    assert abs(one_sided + theta[1] * theta[2]) <= 1e-15  # what the one-sided measure reads


def test_swapping_the_markers_flips_the_sign_and_kernel_matches():
    """Random non-orthonormal axes: m(b, a) = -m(a, b) exactly; the compiled kernel gives the same
    measures and gradients as the numpy reference, also with rest rotations R0."""
    rng = np.random.default_rng(2)
    axes = np.eye(3) + 0.01 * rng.normal(size=(5, 3, 3))
    ms = _states(axes, rng)
    ia, ib = np.array([0, 1, 2, 3]), np.array([4, 3, 0, 2])
    m, ga, gb = relative_rotation_measures(ms, ia, ib)
    m_sw, ga_sw, gb_sw = relative_rotation_measures(ms, ib, ia)
    assert m_sw == pytest.approx(-m, abs=1e-16)
    assert ga_sw == pytest.approx(-gb, abs=1e-15) and gb_sw == pytest.approx(-ga, abs=1e-15)
    R0 = np.stack([_rotation(rng.normal(size=3)) for _ in range(4)])
    for rest in (None, R0):
        m, ga, gb = relative_rotation_measures(ms, ia, ib, rest)
        mk, gak, gbk = kernels.bushing_measures(ms.pos, ms.axes, ms.Jr, ms.Jax, ia, ib, True,
                                                _eye(4) if rest is None else rest)
        assert mk[:, 3:] == pytest.approx(m, abs=1e-15)
        assert gak[:, 3:] == pytest.approx(ga, abs=1e-14) and gbk[:, 3:] == pytest.approx(gb, abs=1e-14)


def test_small_relative_rotation_is_the_rotation_vector():
    """Orthonormal frames, b turned from a by phi (|phi| = 1e-3 rad, a itself turned arbitrarily):
    the measure is phi in a's axes to O(|phi|^3) (the skew part: sin |phi| along the axis)."""
    rng = np.random.default_rng(3)
    Aa = _rotation(np.array([0.4, -0.3, 0.9]))
    phi = 1e-3 * np.array([0.6, -0.48, 0.64])
    Ab = Aa @ _rotation(phi)
    ms = _states(np.stack([Aa, Ab]), rng)
    m = relative_rotation_measures(ms, np.array([0]), np.array([1]))[0][0]
    a = np.linalg.norm(phi)
    assert m == pytest.approx(np.sin(a) * phi / a, abs=1e-16)  # exactly the skew part
    assert np.abs(m - phi).max() <= a**3  # |phi|^3 / 6 in fact


def test_markers_not_aligned_at_rest():
    """b stands half a turn about z from a at rest (the left rail of a track, turned): with its
    rest rotation R0 the measure is again the small rotation phi of b in a's axes, on all three
    axes (the bare skew part would not see phi_x, phi_y there); and zero at rest."""
    rng = np.random.default_rng(4)
    Aa = _rotation(np.array([0.2, 0.1, -0.3]))
    R0 = np.diag([-1.0, -1.0, 1.0])
    phi = 1e-3 * np.array([0.6, -0.48, 0.64])
    for turn, expect in ((np.eye(3), np.zeros(3)), (_rotation(phi), phi)):
        ms = _states(np.stack([Aa, Aa @ turn @ R0]), rng)
        m = relative_rotation_measures(ms, np.array([0]), np.array([1]), R0[None])[0][0]
        assert np.abs(m - expect).max() <= 1e-9, (m, expect)
    bare = relative_rotation_measures(ms, np.array([0]), np.array([1]))[0][0]
    assert np.abs(bare[:2]).max() < 1e-3 * np.abs(phi).max()  # blind to phi_x, phi_y (to first order) without R0
