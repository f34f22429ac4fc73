"""The older home of the MiniGrid experiment's rooms, kept as an alias:
the rooms (:data:`BOX`, :data:`DOOR`, :data:`ROOMS`, :class:`Room`) are the
lab's, in :mod:`rlsp.experiments.rooms`; :func:`map_room` is
:func:`rlsp.simulators.minigrid.map_room`."""

from __future__ import annotations

from rlsp.experiments.rooms import BOX, DOOR, ROOMS, Room
from rlsp.simulators.minigrid import map_room

__all__ = ["BOX", "DOOR", "ROOMS", "Room", "map_room"]
