"""What every body group provides to the system (mbs.system.System).

A *group* holds one or more bodies of the same kind and evaluates them together (the rigid
bodies of a system are one group, vectorized over bodies; each flexible body is a group). The
system places each group's coordinates in contiguous slices of the configuration vector q and
of the velocity vector v (docs/mbs.md, "State order").
"""

from __future__ import annotations

from abc import ABC, abstractmethod

import numpy as np
import scipy.sparse as sp

from mbs.bodies.markers import MarkerStates


class BodyGroup(ABC):
    """Bodies of one kind. nq, nv: coordinates and velocities of the whole group.

    Subclasses set ``names`` (body names), ``nq``, ``nv``, ``n_markers``, ``marker_names``
    (k,) and ``mass_constant``; ``body_of_v`` (nv,) gives the body (index into ``names``) of
    each velocity.
    """

    names: tuple[str, ...]
    nq: int
    nv: int
    n_markers: int
    marker_names: tuple[str, ...]
    mass_constant: bool
    linear: bool
    body_of_v: np.ndarray
    width: int  # velocities per body (the marker Jacobian width)

    # -- state
    @abstractmethod
    def initial_state(self) -> tuple[np.ndarray, np.ndarray]:
        """(nq,), (nv,) initial coordinates and velocities."""

    @abstractmethod
    def retract(self, q: np.ndarray, dv: np.ndarray) -> np.ndarray:
        """(nq,) q composed with the increment dv (nv,) (translations add, rotations q * exp(dv))."""

    @abstractmethod
    def coordinate_names(self) -> tuple[list[str], list[str]]:
        """Labels of the nq coordinates and the nv velocities ("body.x", "body.e0", "body.q3", ...)."""

    def fd_scale(self, q: np.ndarray) -> np.ndarray:
        """(nv,) typical magnitude of a tangent increment, for finite-difference steps."""
        return np.ones(self.nv)

    # -- dynamics
    @abstractmethod
    def mass(self, q: np.ndarray) -> np.ndarray:
        """(nv, nv) mass matrix of the group (block diagonal over its bodies)."""

    def mass_sparse(self, q: np.ndarray) -> sp.csr_matrix:
        """(nv, nv) the mass matrix as CSR (a long system's sparse integration, docs/mbs.md
        "Sparse dynamics"); groups of many bodies override it to skip the dense block."""
        return sp.csr_matrix(self.mass(q))

    @abstractmethod
    def forces(self, t: float, q: np.ndarray, v: np.ndarray, gravity: np.ndarray) -> np.ndarray:
        """(nv,) generalized forces from inertia (quadratic velocity), elasticity, damping and gravity."""

    @abstractmethod
    def markers(self, q: np.ndarray, v: np.ndarray, out: MarkerStates, k0: int, col0: int) -> None:
        """Write the states of the group's markers into rows k0:k0+n_markers of ``out``; the
        group's velocities start at column col0 of the system velocity vector."""

    @abstractmethod
    def marker_accelerations(self, q: np.ndarray, v: np.ndarray, vdot: np.ndarray) -> np.ndarray:
        """(n_markers, 3) global accelerations [m/s^2] of the markers."""

    # -- invariants of motion
    @abstractmethod
    def energy(self, q: np.ndarray, v: np.ndarray, gravity: np.ndarray) -> tuple[float, float]:
        """(kinetic [J], potential [J]: elastic + gravity, zero at the reference configuration)."""

    @abstractmethod
    def momentum(self, q: np.ndarray, v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Linear momentum (3,) [kg m/s] and angular momentum about the global origin (3,) [kg m^2/s]."""

    @property
    def damped(self) -> bool:
        return False
