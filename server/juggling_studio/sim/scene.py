"""The MuJoCo scene as the simulation sees it: model, names resolved once to index arrays.

Everything per step works on numpy views of `MjData` through these indices, so the hot loop
never looks a name up.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import mujoco
import numpy as np

from juggling_studio.robot import scene_path
from juggling_studio.robot.scene import SceneParams

SIDES = ("right", "left")
BALL_RADIUS = SceneParams().ball_radius  # the generator's number, so the two cannot drift apart


def default_scene_path() -> Path:
    """`assets/juggler.xml` of the repository (the robot package owns the file)."""
    return Path(scene_path())


def _contiguous(idx: np.ndarray) -> slice | np.ndarray:
    """A slice when the indices are consecutive: slicing gives a view, fancy indexing a copy."""
    if len(idx) and np.all(np.diff(idx) == 1):
        return slice(int(idx[0]), int(idx[-1]) + 1)
    return idx


@dataclass
class Scene:
    """Model plus the indices of arms, hands and balls."""

    model: mujoco.MjModel
    path: Path
    order: tuple[str, str]  # sides in the stacked 8-vector: model order, so the slices are views
    arm_qpos: np.ndarray  # (8,) qpos addresses, order[0] j1..j4 then order[1] j1..j4
    arm_dof: np.ndarray  # (8,) dof addresses, same order
    arm_act: np.ndarray  # (8,) actuator ids, same order
    hand_site: dict[str, int]
    ball_body: list[int]
    ball_qpos: list[int]  # address of the 7 free-joint coordinates of each ball
    ball_dof: list[int]
    ball_geom: list[int]
    floor_geoms: set[int]
    hand_geoms: dict[str, set[int]]  # geoms attached to each arm (funnel included)
    qpos_slice: slice | np.ndarray = field(init=False)
    dof_slice: slice | np.ndarray = field(init=False)
    act_slice: slice | np.ndarray = field(init=False)

    def __post_init__(self) -> None:
        self.qpos_slice = _contiguous(self.arm_qpos)
        self.dof_slice = _contiguous(self.arm_dof)
        self.act_slice = _contiguous(self.arm_act)

    @property
    def n_balls(self) -> int:
        return len(self.ball_body)

    def side_dofs(self, side: str) -> slice:
        """Positions of a hand's four joints inside the stacked 8-vector."""
        k = self.order.index(side)
        return slice(4 * k, 4 * k + 4)


def _name2id(model: mujoco.MjModel, kind: mujoco.mjtObj, name: str) -> int:
    i = mujoco.mj_name2id(model, kind, name)
    if i < 0:
        raise ValueError(f"the scene has no {kind.name.removeprefix('mjOBJ_').lower()} named {name!r}")
    return i


def _subtree_geoms(model: mujoco.MjModel, root: int) -> set[int]:
    bodies = {root}
    for b in range(model.nbody):
        parent = b
        while parent not in (0, root) and parent != model.body_parentid[parent]:
            parent = model.body_parentid[parent]
        if parent == root:
            bodies.add(b)
    return {g for g in range(model.ngeom) if model.geom_bodyid[g] in bodies}


def _compile_with_parkable_balls(path: Path) -> mujoco.MjModel:
    """The MJCF compiled with gravity compensation on every ball (a session sets it to 0 on the balls it
    juggles, 1 on those it parks: `contacts.set_ball_contacts`). MuJoCo computes compensation only if
    some body had it at compile time (`ngravcomp`): set at run time on a model compiled without it, it
    did nothing, and the parked balls fell through the floor for the whole run, until at 45,152 s of
    simulated time (a 3-ball walk's 96,289th catch) their height passed MuJoCo's 1e10 and it reset the
    physics. A ball's gravcomp changes nothing else: the juggled balls' forces are the same bits."""
    spec = mujoco.MjSpec.from_file(str(path))
    for body in spec.bodies:
        if body.name.startswith("ball"):
            body.gravcomp = 1.0
    return spec.compile()


def load_scene(path: Path | str | None = None, timestep: float | None = None) -> Scene:
    """Load the MJCF and resolve the names of ARCHITECTURE.md."""
    path = Path(path) if path else default_scene_path()
    if not path.exists():
        raise FileNotFoundError(f"scene {path} not found (the robot package writes assets/juggler.xml)")
    model = _compile_with_parkable_balls(path)
    if timestep is not None:
        model.opt.timestep = timestep
    J, A, B, S, G = (mujoco.mjtObj.mjOBJ_JOINT, mujoco.mjtObj.mjOBJ_ACTUATOR, mujoco.mjtObj.mjOBJ_BODY,
                     mujoco.mjtObj.mjOBJ_SITE, mujoco.mjtObj.mjOBJ_GEOM)
    first = {s: model.jnt_qposadr[_name2id(model, J, f"{s}_j1")] for s in SIDES}
    order = tuple(sorted(SIDES, key=first.__getitem__))
    joints = [_name2id(model, J, f"{s}_j{i}") for s in order for i in range(1, 5)]
    acts = [_name2id(model, A, f"{s}_m{i}") for s in order for i in range(1, 5)]
    sites = {s: _name2id(model, S, f"{s}_hand") for s in SIDES}
    balls, bq, bd, bg = [], [], [], []
    while True:
        b = mujoco.mj_name2id(model, B, f"ball{len(balls)}")
        if b < 0:
            break
        j = int(model.body_jntadr[b])
        balls.append(b)
        bq.append(int(model.jnt_qposadr[j]))
        bd.append(int(model.jnt_dofadr[j]))
        g = mujoco.mj_name2id(model, G, f"ball{len(bg)}_geom")
        bg.append(g if g >= 0 else int(model.body_geomadr[b]))
    floors = {g for g in range(model.ngeom) if model.geom_bodyid[g] == 0
              and model.geom_type[g] == mujoco.mjtGeom.mjGEOM_PLANE}
    hand_geoms = {}
    for s in SIDES:
        root = int(model.jnt_bodyid[joints[order.index(s) * 4]])
        hand_geoms[s] = _subtree_geoms(model, root)
    return Scene(
        model=model, path=path, order=order,  # type: ignore[arg-type]
        arm_qpos=np.array([model.jnt_qposadr[j] for j in joints]),
        arm_dof=np.array([model.jnt_dofadr[j] for j in joints]),
        arm_act=np.array(acts), hand_site=sites,
        ball_body=balls, ball_qpos=bq, ball_dof=bd, ball_geom=bg,
        floor_geoms=floors, hand_geoms=hand_geoms,
    )
