"""All-hexahedral prism meshes: a planar line/arc profile meshed in quads and extruded.

Method (docs/meshing.md):

1. The closed profile loop (y, z) [m] becomes a gmsh built-in ("geo") surface in the gmsh
   (X, Y) plane, arcs as true circle arcs (split into pieces of at most 90 degrees), so that
   second-order nodes on boundary edges are placed on the arcs.
2. A mesh-size field follows the small features: on an arc of radius R the size is at most
   ``R * arc_angle``; where the profile is thin (the web, a flange), at most the local
   thickness / ``n_thickness`` (the thickness is measured by casting a ray from the boundary
   along its inward normal); away from these features the size grows by ``GRADING`` per unit
   distance up to ``size``.
3. 2D meshing into quads only, by one of ``QUAD_METHODS``: Blossom recombination of a
   Frontal-Delaunay-for-quads triangulation; Blossom on a coarser mesh with poor quads split
   back and every element subdivided; or coarser Frontal-Delaunay triangles, each split into 3
   quads. ``quad_method="auto"`` meshes one layer with each in turn and keeps the first whose
   minimum scaled Jacobian reaches ``AUTO_ACCEPT`` (else the best one). A method that leaves a
   triangle is rejected: no triangle reaches the extrusion.
4. Structured extrusion along gmsh Z in ``ceil(length / layer_length)`` equal layers with
   recombination -> hex8; for ``order=2`` ``setOrder(2)`` with ``Mesh.SecondOrderIncomplete``
   -> 20-node serendipity hexahedra.
5. gmsh (X, Y, Z) -> component frame (x, y, z) = (Z, X, Y), a cyclic permutation (orientation
   kept): x is the prism axis from 0 to ``length`` and (y, z) the profile coordinates.
   gmsh's hex20 node order is converted to the VTK order of ``cadfem.mesh.model``.
6. Node sets ``surface`` (all boundary nodes), ``end_x0``, ``end_xL``; then the quality gate
   ``check_quality(mesh, min_scaled_jacobian)``.

gmsh runs quietly, single-threaded and without reading configuration files; a session started
here is always finalized. If the caller already holds a gmsh session, a temporary model is used
and removed, and every option changed here is restored.
"""

from __future__ import annotations

import contextlib
import itertools
import math
import signal
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass

import gmsh
import numpy as np

from cadfem.errors import InputError, MeshError
from cadfem.fe.shape import reference_nodes, shape_functions
from cadfem.geometry.curves import Arc, Line, Segment
from cadfem.mesh.model import HexMesh
from cadfem.mesh.quality import check_quality, scaled_jacobian
from cadfem.mesh.surface import boundary_faces

#: gmsh element type -> node permutation to VTK order (``vtk[k] = gmsh[perm[k]]``).
#: gmsh hex20 mid-edge order: 0-1, 0-3, 0-4, 1-2, 1-5, 2-3, 2-6, 3-7, 4-5, 4-7, 5-6, 6-7.
GMSH_TO_VTK = {
    5: np.arange(8),
    17: np.array([0, 1, 2, 3, 4, 5, 6, 7, 8, 11, 13, 9, 16, 18, 19, 17, 10, 12, 14, 15]),
}

#: growth of the mesh size per unit distance from a small feature (dimensionless)
GRADING = 0.3

_MAX_ARC_PIECE = 0.5 * math.pi  # geo-kernel arcs must stay below pi; split at 90 degrees
_BIN_RATIO = 1.05  # relative width of the size bins of the native gmsh size field


# ---------------------------------------------------------------------------- profile checks
def signed_area(loop: Sequence[Segment]) -> float:
    """Signed area 1/2 oint (y dz - z dy) of a closed line/arc loop [m^2] (> 0: CCW)."""
    total = 0.0
    for seg in loop:
        (y0, z0), (y1, z1) = seg.start, seg.end
        if isinstance(seg, Arc):
            cy, cz = seg.center
            total += cy * (z1 - z0) - cz * (y1 - y0) + seg.radius**2 * seg.sweep
        else:
            total += y0 * z1 - z0 * y1
    return 0.5 * total


def _validate_loop(loop: Sequence[Segment]) -> float:
    """Check a closed loop; returns the coordinate tolerance used [m]."""
    if len(loop) < 2:
        raise InputError(f"profile loop needs at least 2 segments, got {len(loop)}")
    for i, seg in enumerate(loop):
        if not isinstance(seg, (Line, Arc)):
            raise InputError(f"profile segment {i} is a {type(seg).__name__}; valid: Line, Arc")
    pts = np.array([seg.start for seg in loop] + [seg.end for seg in loop], dtype=np.float64)
    if not np.all(np.isfinite(pts)):
        raise InputError("profile loop has non-finite coordinates")
    tol = 1e-7 * float(np.ptp(pts, axis=0).max())
    for i, seg in enumerate(loop):
        nxt = loop[(i + 1) % len(loop)]
        gap = float(np.hypot(*(np.subtract(seg.end, nxt.start))))
        if gap > tol:
            raise InputError(
                f"profile loop is not closed: segment {i} ends at {seg.end} but segment "
                f"{(i + 1) % len(loop)} starts at {nxt.start} (gap {gap:.3g} m)"
            )
        if seg.length <= tol:
            raise InputError(f"profile segment {i} has zero length")
        if isinstance(seg, Arc):
            if not (0.0 < abs(seg.sweep) < 2.0 * math.pi):
                raise InputError(f"profile segment {i}: arc sweep must be in (0, 2 pi), got {seg.sweep}")
            end = seg.points(2)[-1]
            miss = float(np.hypot(*(end - np.asarray(seg.end))))
            if miss > tol:
                raise InputError(
                    f"profile segment {i}: arc from {seg.start} about {seg.center} sweeping "
                    f"{seg.sweep:.6g} rad ends {miss:.3g} m away from its end point {seg.end}"
                )
    area = signed_area(loop)
    if area <= 0.0:
        raise InputError(
            f"profile loop has signed area {area:.6g} m^2; it must be counter-clockwise in the "
            "(y, z) plane (positive area, docs/conventions.md)"
        )
    return tol


# ---------------------------------------------------------------------------- size field
def _boundary_samples(loop: Sequence[Segment], size: float, arc_angle: float):
    """Points along the loop with their inward unit normals and arc-based size caps.

    Returns pts (m, 2) [m], normals (m, 2), h_arc (m,) [m] (``inf`` on lines); consecutive
    samples form the closed polyline used for ray casting.
    """
    pts, nrm, cap = [], [], []
    for seg in loop:
        if isinstance(seg, Arc):
            h = min(size, seg.radius * arc_angle)
            n = max(4, math.ceil(3.0 * seg.length / h))
            p = seg.points(n + 1)[:-1]
            radial = (p - np.asarray(seg.center)) / seg.radius
            # tangent = sign(sweep) * (-r_z, r_y); inward (left of travel) = rot90(tangent)
            inward = -np.sign(seg.sweep) * radial
            pts.append(p)
            nrm.append(inward)
            cap.append(np.full(n, h))
        else:
            n = max(2, math.ceil(3.0 * seg.length / size))
            p = seg.points(n + 1)[:-1]
            t = np.subtract(seg.end, seg.start) / seg.length
            pts.append(p)
            nrm.append(np.tile([-t[1], t[0]], (n, 1)))
            cap.append(np.full(n, np.inf))
    return np.vstack(pts), np.vstack(nrm), np.concatenate(cap)


def _ray_thickness(pts: np.ndarray, normals: np.ndarray, chunk: int = 512) -> np.ndarray:
    """(m,) distance [m] from each sample along its inward normal to the closed polyline."""
    m = len(pts)
    q0, d = pts, np.roll(pts, -1, axis=0) - pts  # edge j: q0[j] -> q0[j] + d[j]
    out = np.full(m, np.inf)
    eps = 1e-9 * float(np.ptp(pts, axis=0).max())
    for a in range(0, m, chunk):
        s, n = pts[a : a + chunk, None, :], normals[a : a + chunk, None, :]
        w = q0[None] - s  # (c, m, 2)
        denom = n[..., 0] * d[None, :, 1] - n[..., 1] * d[None, :, 0]
        with np.errstate(divide="ignore", invalid="ignore"):
            t = (w[..., 0] * d[None, :, 1] - w[..., 1] * d[None, :, 0]) / denom
            u = (w[..., 0] * n[..., 1] - w[..., 1] * n[..., 0]) / denom
        ok = (np.abs(denom) > 0.0) & (t > eps) & (u >= 0.0) & (u <= 1.0)
        rows = np.arange(a, min(a + chunk, m))
        ok[np.arange(len(rows)), rows] = False  # the two edges that meet at the sample
        ok[np.arange(len(rows)), rows - 1] = False
        out[a : a + chunk] = np.where(ok, t, np.inf).min(axis=1)
    return out


class _SizeField:
    """h(p) = min(size, min_s (h_s + GRADING |p - s|)) over boundary samples s [m].

    Only samples with h_s < size matter. They are grouped into bins of h_s (ratio
    ``_BIN_RATIO``, each bin using its smallest h_s, so the field never exceeds the target) and
    handed to gmsh as native fields: one ``Distance`` field per bin, a ``MathEval``
    ``h_bin + GRADING * distance`` on it, and a ``Min`` over the bins (evaluated in C++).
    """

    def __init__(self, loop: Sequence[Segment], size: float, n_thickness: int, arc_angle: float,
                 min_size: float = 0.0):
        pts, normals, h_arc = _boundary_samples(loop, size, arc_angle)
        thick = _ray_thickness(pts, normals)
        h = np.minimum(np.minimum(h_arc, thick / n_thickness), size)
        # features finer than min_size (small fillets) are not resolved below it
        h = np.maximum(h, min(min_size, size))
        active = h < size * (1.0 - 1e-9)
        self.size = float(size)
        self.pts = np.ascontiguousarray(pts[active])
        self.h = np.ascontiguousarray(h[active])
        self.h_min = float(h.min())

    def __call__(self, p: np.ndarray) -> np.ndarray:
        """Evaluate in numpy: p (k, 2) profile points [m] -> (k,) size [m] (for checks)."""
        p = np.atleast_2d(p)
        if len(self.h) == 0:
            return np.full(len(p), self.size)
        d = np.linalg.norm(p[:, None, :] - self.pts[None], axis=-1)
        return np.minimum(self.size, (self.h[None] + GRADING * d).min(axis=1))

    def to_gmsh(self, factor: float = 1.0) -> int | None:
        """Add ``factor`` x the field to the current gmsh model; returns its field tag."""
        if len(self.h) == 0:
            return None
        fields = gmsh.model.mesh.field
        k = np.floor(np.log(self.h / self.h_min) / np.log(_BIN_RATIO) + 1e-9).astype(np.int64)
        bins = [np.flatnonzero(k == b) for b in np.unique(k)]
        tags = [[gmsh.model.geo.addPoint(y, z, 0.0) for y, z in self.pts[m]] for m in bins]
        gmsh.model.geo.synchronize()
        evals = []
        for members, point_tags in zip(bins, tags):
            dist = fields.add("Distance")
            fields.setNumbers(dist, "PointsList", point_tags)
            expr = fields.add("MathEval")
            h_bin = float(self.h[members].min())
            a, b = factor * h_bin, factor * GRADING
            fields.setString(expr, "F", f"{a!r} + {b!r} * F{dist}")
            evals.append(expr)
        total = fields.add("Min")
        fields.setNumbers(total, "FieldsList", evals)
        return total


# ---------------------------------------------------------------------------- gmsh session
_BASE_OPTIONS = {
    "General.Terminal": 0,
    "General.Verbosity": 2,
    "General.NumThreads": 1,
    "Mesh.MaxNumThreads1D": 1,
    "Mesh.MaxNumThreads2D": 1,
    "Mesh.MaxNumThreads3D": 1,
    "Mesh.RecombineAll": 0,
    "Mesh.MeshSizeFromPoints": 0,
    "Mesh.MeshSizeFromCurvature": 0,
    "Mesh.MeshSizeExtendFromBoundary": 0,
    "Mesh.MeshSizeFactor": 1,
    "Mesh.ElementOrder": 1,
    "Mesh.SecondOrderIncomplete": 1,  # 20-node serendipity hexahedra
    "Mesh.SecondOrderLinear": 0,  # high-order nodes on the geometry (the arcs)
    "Mesh.HighOrderOptimize": 0,
    "Mesh.Smoothing": 5,
    "Mesh.Algorithm": 6,
    "Mesh.RecombinationAlgorithm": 1,
    "Mesh.RecombineMinimumQuality": 0.01,
    "Mesh.SubdivisionAlgorithm": 0,
}


@dataclass(frozen=True)
class QuadMethod:
    """One way of getting an all-quad profile mesh out of gmsh.

    name : the value of ``extrude_profile(..., quad_method=name)``
    options : gmsh options on top of the base options
    recombine : recombine the surface's triangles into quads (Blossom)
    size_factor : gmsh meshes at ``size_factor`` x the target size where every element is
        split afterwards; calibrated on a plain rectangle so that the mean edge length of the
        final quads is the target size (blossom-split 2.15, triangle-split 2.6)
    """

    name: str
    options: Mapping[str, float]
    recombine: bool
    size_factor: float


#: candidates, in order of preference, for ``quad_method="auto"``
QUAD_METHODS = (
    # Frontal-Delaunay for quads + Blossom perfect matching: the most regular quads, but it
    # can leave a quad with a 180 degree corner where a line meets an arc tangentially.
    QuadMethod("blossom", {"Mesh.Algorithm": 8, "Mesh.RecombinationAlgorithm": 1}, True, 1.0),
    # Blossom at twice the size, quads of poor shape (gmsh eta < 0.5) split back into
    # triangles, then every quad split into 4 and every triangle into 3 quads.
    QuadMethod(
        "blossom-split",
        {"Mesh.Algorithm": 6, "Mesh.RecombinationAlgorithm": 1,
         "Mesh.RecombineMinimumQuality": 0.5, "Mesh.SubdivisionAlgorithm": 1},
        True,
        2.15,
    ),
    # Frontal-Delaunay triangles at twice the size, each split into 3 quads: always all-quad,
    # never a flat corner, less regular.
    QuadMethod("triangle-split", {"Mesh.Algorithm": 6, "Mesh.SubdivisionAlgorithm": 1}, False, 2.6),
)
_METHODS_BY_NAME = {m.name: m for m in QUAD_METHODS}

#: ``quad_method="auto"`` takes the first candidate whose min scaled Jacobian reaches this
AUTO_ACCEPT = 0.3


def initialize_gmsh() -> None:
    """``gmsh.initialize`` without its side effect on SIGPIPE.

    gmsh resets SIGPIPE to the default action (terminate) at the C level, behind Python's back
    (Python ignores SIGPIPE and raises BrokenPipeError instead). Afterwards any write to a
    closed pipe kills the process: ``pipeline.py run | head``, or a process pool whose worker
    died. The handler Python had is put back.
    """
    previous = signal.getsignal(signal.SIGPIPE) if hasattr(signal, "SIGPIPE") else None
    gmsh.initialize(readConfigFiles=False, interruptible=False)
    if previous is not None:
        signal.signal(signal.SIGPIPE, previous)


@contextlib.contextmanager
def _gmsh_model(name: str, options: Mapping[str, float]) -> Iterator[None]:
    """A clean gmsh model with ``options`` set; leaves no gmsh state behind.

    A gmsh session started here is finalized on exit. If the caller already holds one, the
    temporary model is removed and every option changed here is restored.
    """
    own = not gmsh.isInitialized()
    if own:
        initialize_gmsh()
    try:
        saved = {} if own else {k: gmsh.option.getNumber(k) for k in options}
        previous = None if own else gmsh.model.getCurrent()
        for key, value in options.items():
            gmsh.option.setNumber(key, value)
        gmsh.model.add(name)
        gmsh.logger.start()
        try:
            yield
        finally:
            gmsh.logger.stop()
            if not own:
                gmsh.model.remove()
                with contextlib.suppress(Exception):
                    gmsh.model.setCurrent(previous)
                for key, value in saved.items():
                    gmsh.option.setNumber(key, value)
    finally:
        if own:
            gmsh.finalize()


def _gmsh_error(what: str, exc: Exception) -> MeshError:
    log = [line for line in gmsh.logger.get() if "rror" in line][-3:]
    detail = "; ".join(log) if log else str(exc)
    return MeshError(f"gmsh failed to {what}: {detail}")


def _build_surface(loop: Sequence[Segment]) -> int:
    """Add the loop as a geo plane surface in gmsh (X, Y) = profile (y, z); returns its tag."""
    geo = gmsh.model.geo
    corner = [geo.addPoint(seg.start[0], seg.start[1], 0.0) for seg in loop]
    curves = []
    for i, seg in enumerate(loop):
        p0, p1 = corner[i], corner[(i + 1) % len(loop)]
        if isinstance(seg, Line):
            curves.append(geo.addLine(p0, p1))
            continue
        pieces = max(1, math.ceil(abs(seg.sweep) / _MAX_ARC_PIECE - 1e-9))
        inner = seg.points(pieces + 1)[1:-1]
        chain = [p0] + [geo.addPoint(py, pz, 0.0) for py, pz in inner] + [p1]
        centre = geo.addPoint(seg.center[0], seg.center[1], 0.0)
        curves.extend(geo.addCircleArc(a, centre, b) for a, b in itertools.pairwise(chain))
    return geo.addPlaneSurface([geo.addCurveLoop(curves)])


def _extract(volume: int, order: int) -> tuple[np.ndarray, np.ndarray]:
    """Nodes (n, 3) in gmsh (X, Y, Z) and elements (ne, 8|20) in VTK order, compact indices."""
    want = 5 if order == 1 else 17
    types = list(gmsh.model.mesh.getElementTypes(3, volume))
    if types != [want]:
        names = [gmsh.model.mesh.getElementProperties(t)[0] for t in types]
        raise MeshError(f"extruded mesh is not all-hex of order {order}: element types {names}")
    _, conn = gmsh.model.mesh.getElementsByType(want, volume)
    conn = np.asarray(conn, dtype=np.int64).reshape(-1, 8 if order == 1 else 20)
    tags, xyz, _ = gmsh.model.mesh.getNodes()
    tags = np.asarray(tags, dtype=np.int64)
    xyz = np.asarray(xyz, dtype=np.float64).reshape(-1, 3)
    used = np.unique(conn)
    by_tag = np.argsort(tags)
    nodes = xyz[by_tag[np.searchsorted(tags[by_tag], used)]]
    elements = np.searchsorted(used, conn)[:, GMSH_TO_VTK[want]]
    return nodes, elements


def _gmsh_prism(
    loop: Sequence[Segment], length: float, n_layers: int, order: int, field: _SizeField,
    method: QuadMethod,
) -> tuple[np.ndarray, np.ndarray]:
    """Run gmsh once: nodes (n, 3) in the component frame [m], elements (ne, 8|20) VTK order."""
    options = dict(_BASE_OPTIONS)
    options.update(method.options)
    options["Mesh.MeshSizeMax"] = method.size_factor * field.size
    options["Mesh.MeshSizeMin"] = 0.5 * field.h_min
    with _gmsh_model("cadfem_extrude", options):
        try:
            surface = _build_surface(loop)
            out = gmsh.model.geo.extrude(
                [(2, surface)], 0.0, 0.0, length, numElements=[n_layers], heights=[1.0],
                recombine=True,
            )
            gmsh.model.geo.synchronize()
            volume = next(tag for dim, tag in out if dim == 3)
            background = field.to_gmsh(method.size_factor)
            if background is not None:
                gmsh.model.mesh.field.setAsBackgroundMesh(background)
            if method.recombine:
                gmsh.model.mesh.setRecombine(2, surface)
            gmsh.model.mesh.generate(2)  # 2D first: subdivision acts at the end of a generate
            if any(t != 3 for t in gmsh.model.mesh.getElementTypes(2, surface)):
                raise MeshError(f"quad method {method.name!r} left triangles in the profile mesh")
            gmsh.model.mesh.generate(3)
            if order == 2:
                gmsh.model.mesh.setOrder(2)
            xyz, elements = _extract(volume, order)
        except MeshError:
            raise
        except Exception as exc:  # gmsh raises a plain Exception carrying its last error
            raise _gmsh_error(f"mesh the profile with quad method {method.name!r}", exc) from exc
    nodes = np.column_stack([xyz[:, 2], xyz[:, 0], xyz[:, 1]])  # (X, Y, Z) -> (x=Z, y=X, z=Y)
    # gmsh's layer planes carry round-off; put every node exactly on its plane k * L / (n p)
    planes = n_layers * order
    k = np.rint(nodes[:, 0] / length * planes)
    if np.abs(nodes[:, 0] - k * length / planes).max() > 1e-9 * length:
        raise MeshError("extruded nodes do not lie on the layer planes")
    nodes[:, 0] = np.where(k == planes, length, k * (length / planes))
    return nodes, _orient(nodes, elements)


# ---------------------------------------------------------------------------- mesh topology
def _orient(nodes: np.ndarray, elements: np.ndarray) -> np.ndarray:
    """Reorder elements whose Jacobian at the centre is negative (mirror zeta -> -zeta)."""
    etype = "hexahedron" if elements.shape[1] == 8 else "hexahedron20"
    _, dN = shape_functions(etype, np.zeros((1, 3)))
    J = np.einsum("enc,nd->ecd", nodes[elements], dN[0])
    flip = np.linalg.det(J) < 0.0
    if not flip.any():
        return elements
    ref = reference_nodes(etype)
    mirrored = ref * [1.0, 1.0, -1.0]
    perm = np.array([np.flatnonzero(np.all(ref == m, axis=1))[0] for m in mirrored])
    out = elements.copy()
    out[flip] = elements[flip][:, perm]
    return out


def _node_sets(nodes: np.ndarray, elements: np.ndarray, length: float) -> dict[str, np.ndarray]:
    surface = np.unique(boundary_faces(HexMesh(nodes, elements)))
    tol = 1e-9 * length
    x = nodes[surface, 0]
    return {
        "surface": surface,
        "end_x0": surface[np.abs(x) <= tol],
        "end_xL": surface[np.abs(x - length) <= tol],
    }


# ---------------------------------------------------------------------------- public API
def _check_options(length, size, layer_length, order, min_scaled_jacobian, n_thickness,
                   arc_angle, quad_method, min_size=0.0) -> None:
    if order not in (1, 2):
        raise InputError(f"element order must be 1 (hex8) or 2 (hex20), got {order!r}")
    for name, value in (("length", length), ("size", size), ("layer_length", layer_length)):
        if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
            raise InputError(f"{name} must be a positive length in m, got {value!r}")
    if not (isinstance(n_thickness, int) and n_thickness >= 1):
        raise InputError(f"n_thickness must be an integer >= 1, got {n_thickness!r}")
    if not (isinstance(min_size, (int, float)) and math.isfinite(min_size) and 0.0 <= min_size):
        raise InputError(f"min_size must be a length >= 0 m, got {min_size!r}")
    if not (0.0 < arc_angle <= math.pi / 2):
        raise InputError(f"arc_angle must be in (0, pi/2] rad, got {arc_angle!r}")
    if not (0.0 <= min_scaled_jacobian <= 1.0):
        raise InputError(f"min_scaled_jacobian must lie in [0, 1], got {min_scaled_jacobian!r}")
    if quad_method != "auto" and quad_method not in _METHODS_BY_NAME:
        valid = ", ".join(["auto", *_METHODS_BY_NAME])
        raise InputError(f"unknown quad_method {quad_method!r}; valid: {valid}")


def _choose_method(loop, layer_length, order, field, quad_method: str) -> tuple[QuadMethod, float]:
    """The quad method to use and its trial min scaled Jacobian (nan when not tried).

    For "auto", trial meshes of one layer decide.

    The scaled Jacobian of a prism element equals that of its profile quad (the axial edge is
    orthogonal to the profile plane), so one layer of any length measures the final quality.
    """
    if quad_method != "auto":
        return _METHODS_BY_NAME[quad_method], math.nan
    best, best_q, failures = None, -np.inf, []
    for method in QUAD_METHODS:
        try:
            nodes, elements = _gmsh_prism(loop, layer_length, 1, order, field, method)
        except MeshError as exc:
            failures.append(f"{method.name}: {exc}")
            continue
        q = float(scaled_jacobian(HexMesh(nodes, elements)).min())
        if q >= AUTO_ACCEPT:
            return method, q
        if q > best_q:
            best, best_q = method, q
    if best is None:
        raise MeshError("no quad method gave an all-hex mesh: " + "; ".join(failures))
    return best, best_q


def profile_quad_method(
    loop: Sequence[Segment],
    size: float,
    *,
    order: int = 2,
    n_thickness: int = 3,
    arc_angle: float = math.pi / 6,
) -> tuple[str, float]:
    """The quad method ``quad_method="auto"`` picks for this profile and size.

    Returns (method name, minimum scaled Jacobian of its mesh). Same parameters as
    ``extrude_profile``; nothing is extruded beyond one layer.
    """
    _check_options(size, size, size, order, 0.0, n_thickness, arc_angle, "auto")
    loop = tuple(loop)
    _validate_loop(loop)
    field = _SizeField(loop, size, n_thickness, arc_angle)
    method, q = _choose_method(loop, size, order, field, "auto")
    return method.name, q


def extrude_profile(
    loop: Sequence[Segment],
    length: float,
    size: float,
    *,
    layer_length: float | None = None,
    order: int = 2,
    min_scaled_jacobian: float = 0.2,
    n_thickness: int = 3,
    arc_angle: float = math.pi / 6,
    quad_method: str = "auto",
    min_size: float = 0.0,
) -> HexMesh:
    """Mesh a prism: the profile ``loop`` extruded along x from 0 to ``length``, all-hex.

    Parameters
    ----------
    loop : closed counter-clockwise loop of Line / Arc in profile coordinates (y, z) [m]
    length : prism length along x [m]
    size : target element size in the profile plane [m] (the largest size used)
    layer_length : element length along x [m]; ``ceil(length / layer_length)`` equal layers
        (default ``size``)
    order : 1 -> hex8, 2 -> hex20 serendipity (mid-edge nodes on the arcs)
    min_scaled_jacobian : quality gate in [0, 1], see ``cadfem.mesh.quality.check_quality``
    n_thickness : at least about this many elements through thin parts (web, flanges)
    arc_angle : largest angle [rad] one element edge spans on an arc (size <= R * arc_angle)
    min_size : smallest size [m] the feature refinement may ask for (default 0: resolve every
        fillet); small fillets then get fewer, longer element edges (still on the arc)
    quad_method : "auto" (default: the first of ``QUAD_METHODS`` whose minimum scaled
        Jacobian reaches ``AUTO_ACCEPT``, else the best), or one of "blossom",
        "blossom-split", "triangle-split"

    Returns
    -------
    HexMesh with nodes (n, 3) [m] in the component frame (x axis, y, z profile),
    elements (ne, 8 | 20) VTK order, node sets ``"end_x0"``, ``"end_xL"`` (end faces) and
    ``"surface"`` (every boundary node).

    Raises
    ------
    InputError : bad loop (open, clockwise, inconsistent arc) or option
    MeshError : gmsh failure, a non-hex element, or the quality gate
    """
    if layer_length is None:
        layer_length = size
    _check_options(length, size, layer_length, order, min_scaled_jacobian, n_thickness,
                   arc_angle, quad_method, min_size)
    loop = tuple(loop)
    _validate_loop(loop)
    n_layers = max(1, math.ceil(length / layer_length - 1e-9))
    field = _SizeField(loop, size, n_thickness, arc_angle, min_size)
    method, _ = _choose_method(loop, length / n_layers, order, field, quad_method)
    nodes, elements = _gmsh_prism(loop, length, n_layers, order, field, method)
    mesh = HexMesh(nodes, elements, _node_sets(nodes, elements, length))
    check_quality(mesh, min_scaled_jacobian)
    return mesh
