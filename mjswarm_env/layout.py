"""Observation layout: the named slices of one drone's flat observation vector.

The environment writes observations in this order, the trainer's policy splits them with
it, and ``cf_deploy`` generates the on-board observation builder from it. It is plain data
(``to_dict``/``from_dict`` round-trip through JSON) so an exported policy carries its layout.

Order for K neighbours (the paper's default, K = 2, gives 40 values)::

    own        19  position - goal (3, world), velocity (3, world),
                   rotation body->world row-major (9), angular velocity (3, body), altitude (1)
    neighbors  6K  per neighbour, nearest first: relative position (3) then relative
                   velocity (3), both neighbour minus self, world frame, clipped per axis
    neighbor_mask  K values, 1 for a sensed neighbour and 0 for padding; only with
                   ``neighbor_obs="in_range"`` (ablation: every neighbour within range, at
                   most K), otherwise empty
    obstacles   9  ``obstacle_obs="sdf"``: signed distance to the nearest cylinder surface
                   at the 3 x 3 grid points around the drone, flat index 3 * ix + iy (x
                   outer), spacing 0.1 m
               3L  ``obstacle_obs="nearest"`` (ablation): the L nearest cylinders by surface
                   distance, each (axis x - own x, axis y - own y, radius); zero-padded
"""
from __future__ import annotations

from dataclasses import dataclass

OWN_FIELDS = (("rel_goal", 3), ("velocity", 3), ("rotation", 9), ("angular_velocity", 3),
              ("altitude", 1))
OWN_SIZE = sum(n for _, n in OWN_FIELDS)          # 19
NEIGHBOR_SIZE = 6                                 # per neighbour: rel pos (3), rel vel (3)
SDF_SIZE = 9
OBSTACLE_SIZE = 3                                 # per nearest obstacle: rel x, rel y, radius
NEIGHBOR_OBS = ("k_nearest", "in_range")
OBSTACLE_OBS = ("sdf", "nearest")


@dataclass(frozen=True)
class ObservationLayout:
    num_neighbors: int
    neighbor_obs: str = "k_nearest"
    obstacle_obs: str = "sdf"
    num_obstacles: int = 0        # L, for obstacle_obs="nearest"

    def __post_init__(self) -> None:
        if self.neighbor_obs not in NEIGHBOR_OBS:
            raise ValueError(f"neighbor_obs = {self.neighbor_obs!r}; allowed: {NEIGHBOR_OBS}")
        if self.obstacle_obs not in OBSTACLE_OBS:
            raise ValueError(f"obstacle_obs = {self.obstacle_obs!r}; allowed: {OBSTACLE_OBS}")

    @property
    def own(self) -> slice:
        return slice(0, OWN_SIZE)

    @property
    def neighbors(self) -> slice:
        return slice(OWN_SIZE, OWN_SIZE + NEIGHBOR_SIZE * self.num_neighbors)

    @property
    def neighbor_mask(self) -> slice:
        stop = self.neighbors.stop
        return slice(stop, stop + (self.num_neighbors if self.neighbor_obs == "in_range" else 0))

    @property
    def obstacles(self) -> slice:
        start = self.neighbor_mask.stop
        size = SDF_SIZE if self.obstacle_obs == "sdf" else OBSTACLE_SIZE * self.num_obstacles
        return slice(start, start + size)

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
        return {"own": self.own, "neighbors": self.neighbors,
                "neighbor_mask": self.neighbor_mask, "obstacles": self.obstacles}

    def to_dict(self) -> dict:
        return {
            "size": self.size,
            "num_neighbors": self.num_neighbors,
            "neighbor_obs": self.neighbor_obs,
            "obstacle_obs": self.obstacle_obs,
            "num_obstacles": self.num_obstacles,
            "neighbor_size": NEIGHBOR_SIZE,
            "own_fields": [[name, n] for name, n in OWN_FIELDS],
            "sections": {k: [s.start, s.stop] for k, s in self.sections.items()},
        }

    @classmethod
    def from_dict(cls, data: dict) -> "ObservationLayout":
        layout = cls(num_neighbors=int(data["num_neighbors"]),
                     neighbor_obs=data.get("neighbor_obs", "k_nearest"),
                     obstacle_obs=data.get("obstacle_obs", "sdf"),
                     num_obstacles=int(data.get("num_obstacles", 0)))
        if "size" in data and int(data["size"]) != layout.size:
            raise ValueError(f"layout size {data['size']} does not match {layout.size} "
                             f"implied by num_neighbors={layout.num_neighbors}")
        return layout
