"""The in-memory hexahedral mesh passed from meshing to the FE core.

Node order inside an element is the VTK / meshio order:
``hexahedron`` (8 corners) and ``hexahedron20`` (8 corners, then the mid-edge nodes of edges
0-1, 1-2, 2-3, 3-0, 4-5, 5-6, 6-7, 7-4, 0-4, 1-5, 2-6, 3-7).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from types import MappingProxyType

import numpy as np

from cadfem.errors import MeshError

NODES_PER_TYPE = {"hexahedron": 8, "hexahedron20": 20}


@dataclass(frozen=True)
class HexMesh:
    """An all-hex mesh.

    nodes : (n_nodes, 3) float64, node coordinates [m] in the component frame
    elements : (n_elements, 8 | 20) int64, node indices per element (VTK order)
    node_sets : name -> (k,) int64 node indices, e.g. ``"end_x0"``
    """

    nodes: np.ndarray
    elements: np.ndarray
    node_sets: Mapping[str, np.ndarray] = field(default_factory=dict)

    def __post_init__(self) -> None:
        nodes = np.ascontiguousarray(self.nodes, dtype=np.float64)
        elements = np.ascontiguousarray(self.elements, dtype=np.int64)
        if nodes.ndim != 2 or nodes.shape[1] != 3:
            raise MeshError(f"nodes must have shape (n, 3), got {nodes.shape}")
        if elements.ndim != 2 or elements.shape[1] not in (8, 20):
            raise MeshError(
                f"elements must be hexahedra with 8 or 20 nodes, got shape {elements.shape}"
            )
        if elements.size and (elements.min() < 0 or elements.max() >= len(nodes)):
            raise MeshError("element connectivity refers to nodes that do not exist")
        nodes.setflags(write=False)
        elements.setflags(write=False)
        sets = {}
        for name, idx in dict(self.node_sets).items():
            arr = np.ascontiguousarray(idx, dtype=np.int64)
            arr.setflags(write=False)
            sets[name] = arr
        object.__setattr__(self, "nodes", nodes)
        object.__setattr__(self, "elements", elements)
        object.__setattr__(self, "node_sets", MappingProxyType(sets))

    @property
    def element_type(self) -> str:
        """meshio cell type name: ``hexahedron`` or ``hexahedron20``."""
        return "hexahedron" if self.elements.shape[1] == 8 else "hexahedron20"

    @property
    def n_nodes(self) -> int:
        return int(self.nodes.shape[0])

    @property
    def n_elements(self) -> int:
        return int(self.elements.shape[0])

    def with_node_sets(self, **sets: np.ndarray) -> HexMesh:
        """A copy with extra (or replaced) node sets."""
        merged = dict(self.node_sets)
        merged.update(sets)
        return HexMesh(self.nodes, self.elements, merged)
