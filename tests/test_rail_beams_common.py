"""Shared by the rail-support tests: an Euler-Bernoulli beam of cubic Hermite elements, to check
the beam-on-elastic-foundation formulas of mbs/track against discretely supported rails."""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp


def hermite_beam(EI: float, h: float, elements: int) -> sp.csr_matrix:
    """(2 (elements + 1))^2 stiffness of a straight beam of ``elements`` equal elements of
    length ``h`` [m] and bending stiffness ``EI`` [N m^2]; the coordinates per node are
    (w, w'), free ends."""
    ke = EI / h ** 3 * np.array([[12, 6 * h, -12, 6 * h], [6 * h, 4 * h * h, -6 * h, 2 * h * h],
                                 [-12, -6 * h, 12, -6 * h], [6 * h, 2 * h * h, -6 * h, 4 * h * h]])
    dofs = 2 * np.arange(elements)[:, None] + np.arange(4)[None, :]        # (ne, 4)
    rows = np.repeat(dofs, 4, axis=1).ravel()
    cols = np.tile(dofs, (1, 4)).ravel()
    n = 2 * (elements + 1)
    return sp.coo_matrix((np.tile(ke.ravel(), elements), (rows, cols)), shape=(n, n)).tocsr()
