"""MiniGrid (``pip install minigrid``): an adapter that saves and restores
a MiniGrid environment's state, and a default set of features.

A state is the agent's position and direction, the object it carries, and
every cell's object with its state (a door open, closed or locked; a box
with what it contains): compared by value, so the state a user reached by
hand equals the one enumeration reaches from a fresh reset. Objects are
rebuilt from a copy of the first object seen with each description, one
instance per cell, so a toggle in one state never leaks into another.
Environments whose objects carry other mutable state need their own
adapter (:class:`rlsp.simulators.Adapter`), and so do environments whose
``step`` reads objects it holds itself rather than the grid (MiniGrid's
Unlock checks ``self.door``, KeyCorridor ``self.carrying == self.obj``,
DynamicObstacles moves ``self.obstacles``): a restored state would not
update them, so the adapter refuses such an environment rather than give
it wrong dynamics.
"""

from __future__ import annotations

import copy
from typing import Any, Callable, Dict, Hashable, Iterator, List, Optional, Sequence, Tuple, Union

import numpy as np

from rlsp.errors import InvalidInputError

#: MiniGrid's actions, in its order: the MDP keeps this order.
ACTION_NAMES = ("left", "right", "forward", "pickup", "drop", "toggle", "done")

#: A cell's object, described: (class name, colour, door state, contents).
_Description = Tuple[str, str, int, int]

# Door states as MiniGrid encodes them.
_OPEN, _CLOSED, _LOCKED = 0, 1, 2


def _door_state(obj: Any) -> int:
    if getattr(obj, "is_open", False):
        return _OPEN
    return _LOCKED if getattr(obj, "is_locked", False) else _CLOSED


def _objects(u: Any) -> Iterator[Any]:
    """Every object of the environment: the grid's, the carried one, and
    what boxes contain."""
    stack = [o for o in u.grid.grid if o is not None]
    if u.carrying is not None:
        stack.append(u.carrying)
    while stack:
        o = stack.pop()
        yield o
        if getattr(o, "contains", None) is not None:
            stack.append(o.contains)


def _held_objects(u: Any) -> List[str]:
    """The environment's attributes, other than the grid and the carried
    object, that hold world objects (or lists of them)."""
    from minigrid.core.world_object import WorldObj

    names = []
    for name, value in vars(u).items():
        if name in ("grid", "carrying") or name.startswith("__"):
            continue
        items = value if isinstance(value, (list, tuple)) else [value]
        if any(isinstance(v, WorldObj) for v in items):
            names.append(f"self.{name}")
    return sorted(names)


class MiniGridAdapter:
    """Saves, restores and steps a MiniGrid environment.

    Args:
        actions: the MiniGrid actions the MDP has, by name or value (default
            all seven: left, right, forward, pickup, drop, toggle, done);
            "done" does nothing, so it is the MDP's no-op when kept.
    """

    def __init__(self, actions: Optional[Sequence[Any]] = None) -> None:
        chosen = list(ACTION_NAMES) if actions is None else list(actions)
        values: List[int] = []
        for a in chosen:
            if isinstance(a, str):
                if a not in ACTION_NAMES:
                    raise InvalidInputError(f"MiniGrid has no action {a!r}; its actions are {', '.join(ACTION_NAMES)}")
                values.append(ACTION_NAMES.index(a))
            elif isinstance(a, (int, np.integer)) and 0 <= int(a) < len(ACTION_NAMES):
                values.append(int(a))
            else:
                raise InvalidInputError(f"a MiniGrid action is a name ({', '.join(ACTION_NAMES)}) or 0..6, got {a!r}")
        if len(set(values)) != len(values) or not values:
            raise InvalidInputError(f"actions must be distinct and not empty, got {chosen!r}")
        self._actions = values
        # Code 0 is an empty cell; 1.. index _descriptions.
        self._descriptions: List[Optional[_Description]] = [None]
        self._prototypes: List[Any] = [None]
        self._code_of: Dict[_Description, int] = {}
        # Codes of objects whose description cannot change (not doors), by
        # id, with the object kept alive so its id is never reused.
        self._static: Dict[int, Tuple[Any, int]] = {}
        # One instance per (cell, code) and per carried code.
        self._instances: Dict[Tuple[int, int], Any] = {}
        # Set in worker processes, which must not invent codes.
        self._frozen = False

    @property
    def action_names(self) -> List[str]:
        """The MDP's actions, by MiniGrid's names."""
        return [ACTION_NAMES[a] for a in self._actions]

    @property
    def noop(self) -> Optional[int]:
        """The MDP's index of "done" (which does nothing), if kept."""
        return self._actions.index(6) if 6 in self._actions else None

    def actions(self, env: Any) -> Sequence[int]:
        return self._actions

    # Descriptions and their codes.

    def prepare(self, env: Any) -> None:
        """Registers every object of the environment's grid (and what the
        boxes contain), doors in each of their three states, so that worker
        processes agree on the codes of every state they can reach; refuses
        an environment that holds objects of its own (see the module)."""
        u = env.unwrapped
        held = _held_objects(u)
        if held:
            raise InvalidInputError(
                f"{type(u).__name__} keeps its own references to grid objects ({', '.join(held)}), which its step "
                "reads; restored states would not update them, so MiniGridAdapter cannot enumerate it. "
                "Write an adapter that restores them too (rlsp.simulators.Adapter)"
            )
        for o in _objects(u):
            if o.type == "door":
                for state in (_OPEN, _CLOSED, _LOCKED):
                    variant = copy.deepcopy(o)
                    variant.is_open, variant.is_locked = state == _OPEN, state == _LOCKED
                    self._code(variant)
            else:
                self._code(o)

    def _code(self, obj: Any) -> int:
        if obj is None:
            return 0
        known = self._static.get(id(obj))
        if known is not None:
            return known[1]
        door = obj.type == "door"
        state = _door_state(obj) if door else 0
        desc = (type(obj).__name__, str(obj.color), state, self._code(getattr(obj, "contains", None)))
        code = self._code_of.get(desc)
        if code is None:
            if self._frozen:
                raise InvalidInputError(
                    f"an object the MDP was not built with ({desc[0]} {desc[1]}) is in the grid; a worker process "
                    "or an unpickled MDP knows only the objects of the reset grid: enumerate with workers=1, "
                    "or build the MDP again from this environment"
                )
            code = len(self._descriptions)
            self._descriptions.append(desc)
            self._prototypes.append(copy.deepcopy(obj))
            self._code_of[desc] = code
        if not door:
            self._static[id(obj)] = (obj, code)
        return code

    def _instance(self, place: int, code: int) -> Any:
        obj = self._instances.get((place, code))
        if obj is None:
            obj = copy.deepcopy(self._prototypes[code])
            self._instances[(place, code)] = obj
        desc = self._descriptions[code]
        if desc is not None and obj.type == "door":
            obj.is_open = desc[2] == _OPEN
            obj.is_locked = desc[2] == _LOCKED
        return obj

    # The protocol.

    def save(self, env: Any) -> Hashable:
        u = env.unwrapped
        if getattr(u, "grid", None) is None or getattr(u, "agent_pos", None) is None:
            raise InvalidInputError("the MiniGrid environment has no state yet; call env.reset() first")
        code = self._code
        static = self._static
        cells = tuple([0 if o is None else (static[id(o)][1] if id(o) in static else code(o)) for o in u.grid.grid])
        x, y = u.agent_pos
        return (int(x), int(y), int(u.agent_dir), code(u.carrying), u.grid.width, cells)

    def restore(self, env: Any, snapshot: Any) -> None:
        x, y, direction, carried, width, cells = snapshot
        u = env.unwrapped
        grid = u.grid
        if grid.width != width or len(grid.grid) != len(cells):
            raise InvalidInputError(
                f"the state is of a {width}-wide grid of {len(cells)} cells; the environment's is "
                f"{grid.width} wide with {len(grid.grid)} cells (a different layout)"
            )
        instance = self._instance
        grid.grid[:] = [None if c == 0 else instance(i, c) for i, c in enumerate(cells)]
        u.carrying = None if carried == 0 else instance(-1, carried)
        u.agent_pos = (x, y)
        u.agent_dir = direction

    def step(self, env: Any, action: int) -> bool:
        u = env.unwrapped
        # The MDP has no clock: MiniGrid's time limit never truncates.
        u.step_count = 0
        _, _, terminated, _, _ = u.step(action)
        return bool(terminated)

    def __getstate__(self) -> Dict[str, Any]:
        state = self.__dict__.copy()
        # Object ids do not survive pickling; the codes are rebuilt from
        # the descriptions (the prototypes are pickled).
        state["_static"] = {}
        state["_instances"] = {}
        state["_frozen"] = True
        return state


class MiniGridFeatures:
    """The default features of a MiniGrid room, named after what is in it
    when built (call it on the reset environment):

    - ``box_<colour>``: boxes of that colour not destroyed (on the grid or
      carried); toggling a box destroys it, MiniGrid's vase;
    - ``door_<colour>_open``, ``door_<colour>_locked``: doors of that
      colour in that state (a closed, unlocked door counts in neither);
    - ``key_<colour>_carried``, ``ball_<colour>_carried``: carried objects;
    - ``on_goal``, ``on_lava``: where the agent stands.
    """

    def __init__(self, env: Any) -> None:
        u = env.unwrapped
        kinds = {(o.type, o.color) for o in _objects(u)}
        names: List[str] = []
        for t, c in sorted(kinds):
            if t == "box":
                names.append(f"box_{c}")
            elif t == "door":
                names += [f"door_{c}_open", f"door_{c}_locked"]
            elif t in ("key", "ball"):
                names.append(f"{t}_{c}_carried")
        names += ["on_goal", "on_lava"]
        self.names = names
        self._index = {n: i for i, n in enumerate(names)}

    def __call__(self, env: Any) -> np.ndarray:
        u = env.unwrapped
        phi = np.zeros(len(self.names))
        index = self._index

        def add(name: str) -> None:
            i = index.get(name)
            if i is not None:
                phi[i] += 1.0

        for o in u.grid.grid:
            if o is None:
                continue
            if o.type == "box":
                add(f"box_{o.color}")
            elif o.type == "door":
                if o.is_open:
                    add(f"door_{o.color}_open")
                elif o.is_locked:
                    add(f"door_{o.color}_locked")
        if u.carrying is not None:
            t, c = u.carrying.type, u.carrying.color
            add(f"box_{c}" if t == "box" else f"{t}_{c}_carried")
        here = u.grid.get(*u.agent_pos)
        if here is not None and here.type == "goal":
            add("on_goal")
        if here is not None and here.type == "lava":
            add("on_lava")
        return phi


_DIRECTIONS = {"east": 0, "south": 1, "west": 2, "north": 3}


def map_room(rows: Union[str, Sequence[str]], **kwargs: Any) -> Any:
    """A MiniGrid environment whose grid is the map ``rows``, reset to its
    one layout (the seed does not change it); ``kwargs`` go to
    ``MiniGridEnv``. Needs ``pip install minigrid``.

    ``rows`` is a map in the problem files' map language: a multi-line
    string (or a list of its rows) of whitespace-separated tokens, read by
    the same tokenizer with the same legend (docs/problem-files.md, section
    "Maps", its MiniGrid column): the agent is an arrow facing that way,
    ``.`` floor, ``0`` the goal, ``#`` wall, ``X`` a red box (destroyed when
    toggled), ``D`` / ``d`` a closed / open yellow door, ``K`` a blue key,
    ``L`` lava; a token stacks the agent on a goal, an open door or lava
    (``>0``). The compact form, rows of one character per cell without
    spaces (``"#>.G#"``, with ``G`` the goal and ``B`` the box), is read too.
    A bad map raises :class:`rlsp.InvalidInputError` naming its row and
    column and the characters allowed.
    """
    from minigrid.core.grid import Grid
    from minigrid.core.mission import MissionSpace
    from minigrid.core.world_object import Box, Door, Goal, Key, Lava, Wall
    from minigrid.minigrid_env import MiniGridEnv

    from rlsp._rlsp import _room_map

    if isinstance(rows, str):
        text = rows
    elif all(isinstance(r, str) for r in rows):
        text = "\n".join(rows)
    else:
        raise InvalidInputError(f"a room's map is a string or a list of strings (its rows), got {rows!r}")
    cells, (ax, ay, facing) = _room_map(text)
    makers: Dict[str, Callable[[], Any]] = {
        "wall": Wall,
        "goal": Goal,
        "lava": Lava,
        "box": lambda: Box("red"),
        "door": lambda: Door("yellow"),
        "open_door": lambda: Door("yellow", is_open=True),
        "key": lambda: Key("blue"),
    }

    class MapRoom(MiniGridEnv):
        def __init__(self) -> None:
            super().__init__(
                mission_space=MissionSpace(mission_func=lambda: "reach the goal"),
                width=len(cells[0]),
                height=len(cells),
                see_through_walls=True,
                max_steps=10_000,
                **kwargs,
            )

        def _gen_grid(self, w: int, h: int) -> None:
            self.grid = Grid(w, h)
            for y, row in enumerate(cells):
                for x, name in enumerate(row):
                    if name is not None:
                        self.put_obj(makers[name](), x, y)
            self.agent_pos = (ax, ay)
            self.agent_dir = _DIRECTIONS[facing]
            self.mission = "reach the goal"

    return MapRoom()
