"""New materials for some markers, as an increment a process returns and the model applies."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .swarm import MarkerSwarm


@dataclass
class MaterialChange:
    """New materials (and property values) for some markers: erosion, deposition, reactions.

    Attributes
    ----------
    index : ndarray of int
        Marker indices (into the current swarm).
    material : ndarray of int
        Their new material ids.
    properties : dict of str to ndarray
        New values of marker properties for the same markers (optional).
    """

    index: np.ndarray
    material: np.ndarray
    properties: dict = field(default_factory=dict)

    def apply_to(self, markers: MarkerSwarm, n_materials: int) -> int:
        """Set the new materials and values on ``markers``; return the number of markers changed."""
        index = np.asarray(self.index, dtype=np.intp)
        material = np.broadcast_to(np.asarray(self.material), index.shape)
        if index.size and (index.min() < 0 or index.max() >= len(markers)):
            raise ValueError(f"MaterialChange index must be in [0, {len(markers)}), got "
                             f"[{int(index.min())}, {int(index.max())}]")
        if material.size and (material.min() < 0 or material.max() >= n_materials):
            raise ValueError(f"MaterialChange material ids must be in [0, {n_materials}), got "
                             f"[{int(material.min())}, {int(material.max())}]")
        markers.material[index] = material
        for name, values in self.properties.items():
            markers[name][index] = values
        return int(index.size)


__all__ = ["MaterialChange"]
