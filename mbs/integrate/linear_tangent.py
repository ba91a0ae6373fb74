"""Analytic static tangent of linear bodies and unstressed bushings (no finite differences).

``K = -dQ/dq`` at (q, v = 0) for a system whose bodies' forces are linear in q (ground-referenced
flexible bodies: their constant K0) or do not depend on q at all (rigid bodies: their forces
depend on the velocities and gravity only; the ground), and whose force elements are all
bushings that carry no force at q (no preload, unstressed): the bushings' tangent is then
exactly ``sum G^T K G`` (:meth:`mbs.forces.bushing.Bushings.tangent`; the term of the measures'
curvature times the force vanishes with the force). Any other system gives None: use the
finite-difference :class:`mbs.integrate.jacobian.TangentJacobian`, which the tests compare this with.
``sparse=True`` returns the same matrix in CSR form (long chains of bodies, docs/mbs.md "Sparse statics").
"""

from __future__ import annotations

import numpy as np

from mbs.bodies.ground import Ground
from mbs.bodies.ground_flex import GroundFlexBody
from mbs.bodies.rigid import RigidBodies
from mbs.forces.bushing import Bushings
from mbs.forces.tangent import BlockSum, Matrix
from mbs.system.system import System

#: a bushing measure below this [m, rad] counts as unstressed (the round-off of the initial measures)
UNSTRESSED = 1e-12


def static_tangent(system: System, q: np.ndarray, sparse: bool = False) -> Matrix | None:
    """(n_v, n_v) ``-dQ/dq`` at (q, v = 0), or None where the system is not of the kind above;
    ``sparse``: a CSR matrix."""
    n = system.n_v
    K = BlockSum(n, sparse)
    for g, vs in zip(system.groups, system.v_slices):
        if isinstance(g, GroundFlexBody):
            K.add(vs, vs, g.K0)
        elif not isinstance(g, (RigidBodies, Ground)):
            return None
    if system.n_c:
        return None
    ms = system.marker_states(q, np.zeros(n))
    parts = []
    for fs in system.force_sets:
        if not isinstance(fs, Bushings) or np.any(fs.F0 != 0.0):
            return None
        if fs.n and np.abs(fs.measures(ms)[0]).max() > UNSTRESSED:
            return None
        parts.append(fs.tangent(ms, n, sparse))
    out = K.result()
    for p in parts:
        out += p  # in place where dense; a new CSR matrix where sparse
    return out
