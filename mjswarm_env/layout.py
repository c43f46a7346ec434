"""Observation layout: the named slices of one drone's flat observation vector.

The environment writes observations in this order, the trainer's policy splits them with
it, and ``cf_deploy`` generates the on-board observation builder from it. It is plain data
(``to_dict``/``from_dict`` round-trip through JSON) so an exported policy carries its layout.

Order for K neighbours (K = 2 gives 40 values)::

    own        19  position - goal (3, world), velocity (3, world),
                   rotation body->world row-major (9), angular velocity (3, body), altitude (1)
    neighbors  6K  per neighbour, nearest first: relative position (3) then relative
                   velocity (3), both neighbour minus self, world frame, clipped per axis
    obstacles   9  signed distance to the nearest cylinder surface at the 3 x 3 grid points
                   around the drone, flat index 3 * ix + iy (x outer), spacing 0.1 m
"""
from __future__ import annotations

from dataclasses import dataclass

OWN_FIELDS = (("rel_goal", 3), ("velocity", 3), ("rotation", 9), ("angular_velocity", 3),
              ("altitude", 1))
OWN_SIZE = sum(n for _, n in OWN_FIELDS)          # 19
NEIGHBOR_SIZE = 6                                 # per neighbour: rel pos (3), rel vel (3)
SDF_SIZE = 9


@dataclass(frozen=True)
class ObservationLayout:
    num_neighbors: int
    neighbor_obs: str = "k_nearest"
    obstacle_obs: str = "sdf"

    @property
    def own(self) -> slice:
        return slice(0, OWN_SIZE)

    @property
    def neighbors(self) -> slice:
        return slice(OWN_SIZE, OWN_SIZE + NEIGHBOR_SIZE * self.num_neighbors)

    @property
    def obstacles(self) -> slice:
        return slice(self.neighbors.stop, self.neighbors.stop + SDF_SIZE)

    @property
    def size(self) -> int:
        return self.obstacles.stop

    def own_field(self, name: str) -> slice:
        """Slice of one named own-state field, e.g. ``own_field("rotation")``."""
        start = 0
        for field_name, n in OWN_FIELDS:
            if field_name == name:
                return slice(start, start + n)
            start += n
        raise KeyError(f"unknown own-state field {name!r}; known: {[f for f, _ in OWN_FIELDS]}")

    @property
    def sections(self) -> dict[str, slice]:
        return {"own": self.own, "neighbors": self.neighbors, "obstacles": self.obstacles}

    def to_dict(self) -> dict:
        return {
            "size": self.size,
            "num_neighbors": self.num_neighbors,
            "neighbor_obs": self.neighbor_obs,
            "obstacle_obs": self.obstacle_obs,
            "neighbor_size": NEIGHBOR_SIZE,
            "own_fields": [[name, n] for name, n in OWN_FIELDS],
            "sections": {k: [s.start, s.stop] for k, s in self.sections.items()},
        }

    @classmethod
    def from_dict(cls, data: dict) -> "ObservationLayout":
        layout = cls(num_neighbors=int(data["num_neighbors"]),
                     neighbor_obs=data.get("neighbor_obs", "k_nearest"),
                     obstacle_obs=data.get("obstacle_obs", "sdf"))
        if "size" in data and int(data["size"]) != layout.size:
            raise ValueError(f"layout size {data['size']} does not match {layout.size} "
                             f"implied by num_neighbors={layout.num_neighbors}")
        return layout
