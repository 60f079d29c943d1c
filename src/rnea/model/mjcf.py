"""MJCF import (``rnea import-mjcf``, and an MJCF file as ROBOT), through the ``mujoco``
package (the optional extra ``rnea[mjcf]``): the model is compiled by MuJoCo and its arrays
read, so that defaults, classes and includes mean what MuJoCo says they mean.

* bodies: hinge -> revolute, slide -> prismatic, ball -> ``type: ball`` (its ``center`` the
  joint's pos; its columns are qpos's quaternion and qvel's angular velocity, as MuJoCo's;
  armature and damping on it are left out, a warning); a body with several joints becomes a chain
  of links at the body's frame, massless but the last (MuJoCo applies a body's joints in
  order, each about its axis as the previous ones moved it); a body without joints is
  welded to its parent, its inertia merged; bodies welded to the world are dropped (they
  do not move);
* a free joint on a child of the world makes the robot floating: {b} is that body's frame;
* each link's ``joint`` is the MJCF joint's name; q counts from qpos0 (q = qpos - qpos0);
* each named site is a frame (top-level ``frames``) of that name on its body's link (a
  jointless body's site on the link it is welded to, the poses composed; a site on the
  world or a body welded to it on the fixed base; one on the world of a floating robot is
  left out, a warning); a site named like a link or another frame is ``NAME_site`` (a
  warning); unnamed sites are left out;
* dof_armature -> ``armature``, dof_damping -> ``viscous``, opt.gravity -> ``gravity``;
* ``effort_limit``: the joint's ``actuatorfrcrange`` when limited, else the sum over the
  joint's actuators (joint transmission) of |gear| max|forcerange| (force-limited) or, for
  a motor, |gear gain| max|ctrlrange| (control-limited); none if any of them is unlimited
  or another kind. MJCF has no velocity limit.

* equality constraints: ``joint`` -> the follower's ``mimic`` key (multiplier polycoef[1],
  offset polycoef[0]: both count q from qpos0; a quadratic or higher term, or no joint2, is
  an error); ``connect`` -> a ``point`` loop and ``weld`` -> a ``weld`` loop (top-level
  ``loops``, rnea.model.loops) between two frames written under ``frames``: a connect's
  anchor on each body (MuJoCo's, at qpos0), a weld's anchor on body2 and that point on body1
  with body2's axes there (the relpose), or the two sites' frames; the loops' ``actuated``
  joints are those of the joint actuators. An inactive equality is left out (a warning);
  any other kind is an error.

Tendons that apply a force are errors; force-free tendons (humanoid.xml has two), joint
springs, friction loss, a weld's torquescale, and armature or damping on a free joint are
warnings (rnea leaves them out).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..errors import RobotError
from . import lie

#: What the written YAML's header says about its frames.
FRAMES_NOTE = (
    "Frames: each link's {i} has its origin at the centre of mass of its MuJoCo "
    "body (with the bodies welded to it merged) and the body frame's axes; a "
    "body's joints but the last are massless links at the body frame. A floating "
    "base's {b} is its body's frame. q counts from the model's qpos0 (q = qpos - "
    "qpos0, source.qpos0); gravity is MuJoCo's opt.gravity, in the world."
)


def _pose(mujoco, pos, quat) -> np.ndarray:
    T = np.eye(4)
    R = np.empty(9)
    mujoco.mju_quat2Mat(R, np.asarray(quat, dtype=np.float64))
    T[:3, :3] = R.reshape(3, 3)
    T[:3, 3] = pos
    return T


#: MuJoCo's warnings since the last compile (see :func:`_compile`).
_MUJOCO_SAID: list = []


def _compile(path, source):
    """(mujoco, the compiled MjModel, MuJoCo's warnings as lines)."""
    try:
        import mujoco
    except ImportError:
        raise RobotError(
            "reading MJCF needs the mujoco package: pip install 'rnea[mjcf]'", source
        ) from None
    # Without a handler of its own, MuJoCo appends its warnings to MUJOCO_LOG.TXT in the
    # working directory: a file the user did not ask for. They become rnea's warnings. The
    # handler stays for the process (MuJoCo may warn again later, e.g. from another model).
    mujoco.set_mju_user_warning(_MUJOCO_SAID.append)
    del _MUJOCO_SAID[:]
    try:
        model = mujoco.MjModel.from_xml_path(str(path))
    except Exception as exc:  # MuJoCo's compiler errors: one line
        raise RobotError(
            f"MuJoCo cannot compile it: {' '.join(str(exc).split())}", source
        ) from None
    said = [f"MuJoCo: {' '.join(str(text).split())}" for text in _MUJOCO_SAID]
    del _MUJOCO_SAID[:]
    return mujoco, model, said


def import_mjcf(path, source: str | None = None, name: str | None = None) -> tuple[dict, list]:
    """(the rnea YAML description as a dict, warnings) of the MJCF file ``path``."""
    source = source or str(path)
    mujoco, mm, said = _compile(path, source)
    J = mujoco.mjtJoint
    warnings = list(dict.fromkeys(said))

    def jname(j):
        return mm.joint(j).name or f"joint{j}"

    def bname(b):
        return mm.body(b).name or f"body{b}"

    for k in range(mm.ntendon):
        # A tendon with no spring, damper, friction or limit applies no force (gymnasium's
        # humanoid has two, for sensing): named in a warning. Any other is an error.
        tendon = mm.tendon(k).name or f"tendon{k}"
        if (
            mm.tendon_stiffness[k]
            or mm.tendon_damping[k]
            or mm.tendon_frictionloss[k]
            or mm.tendon_limited[k]
        ):
            raise RobotError(
                f"tendon '{tendon}' has a spring, damper, friction or limit: rnea "
                "models joints only",
                source,
                "tendon",
            )
        warnings.append(
            f"tendon '{tendon}': applies no force (no spring, damper, friction or limit); left out"
        )
    equalities = _equalities(mujoco, mm, jname, warnings, source)
    for j in range(mm.njnt):
        if mm.jnt_type[j] == J.mjJNT_BALL:
            a = mm.jnt_qposadr[j]
            if np.abs(mm.qpos0[a : a + 4] - [1.0, 0.0, 0.0, 0.0]).max() > 1e-12:
                raise RobotError(
                    "a ball joint's qpos0 must be the identity quaternion (rnea's "
                    "quaternion columns are qpos)",
                    source,
                    f"joint '{jname(j)}'",
                )
            d = mm.jnt_dofadr[j]
            if np.any(mm.dof_armature[d : d + 3]) or np.any(mm.dof_damping[d : d + 3]):
                warnings.append(
                    f"joint '{jname(j)}': armature and damping on a ball joint are left out"
                )
        if mm.jnt_type[j] == J.mjJNT_FREE and (
            mm.jnt_bodyid[j] == 0 or mm.body_parentid[mm.jnt_bodyid[j]] != 0
        ):
            raise RobotError(
                "a free joint is only supported on a child of the world (the floating base)",
                source,
                f"joint '{jname(j)}'",
            )
        if mm.jnt_stiffness[j] != 0.0:
            warnings.append(
                f"joint '{jname(j)}': its spring (stiffness {mm.jnt_stiffness[j]:g}) is left out"
            )
    for d in range(mm.nv):
        if mm.dof_frictionloss[d] != 0.0:
            warnings.append(
                f"joint '{jname(mm.dof_jntid[d])}': friction loss "
                f"{mm.dof_frictionloss[d]:g} is left out"
            )
    free = [j for j in range(mm.njnt) if mm.jnt_type[j] == J.mjJNT_FREE]
    if len(free) > 1:
        raise RobotError(f"{len(free)} free joints: rnea models one robot on one base", source)
    root = mm.jnt_bodyid[free[0]] if free else 0
    if free:
        if mm.body_jntnum[root] != 1:
            raise RobotError(
                "the free joint's body has other joints too", source, f"body '{bname(root)}'"
            )
        d0 = mm.jnt_dofadr[free[0]]
        if np.any(mm.dof_armature[d0 : d0 + 6]) or np.any(mm.dof_damping[d0 : d0 + 6]):
            warnings.append(
                f"joint '{jname(free[0])}': armature and damping on the free joint are left out"
            )
    from .urdf import lumped_inertia

    nb = mm.nbody
    if free:
        # One floating tree: a jointed body hanging off the world beside the free body would
        # be a second robot (on a fixed base), not a branch of the free one.
        in_tree = [False] * nb
        for b in range(1, nb):
            p = mm.body_parentid[b]
            in_tree[b] = b == root or in_tree[p]
            if mm.body_jntnum[b] and not in_tree[b]:
                raise RobotError(
                    f"a jointed body on the world beside the free body "
                    f"'{bname(root)}': rnea models one robot, a tree on one base "
                    "(import it alone, or weld it)",
                    source,
                    f"body '{bname(b)}'",
                )
    H = [np.eye(4) for _ in range(nb)]  # home frames, the root's at the identity if floating
    # The link a body moves with: -1 the base (world or free body), None welded to the world.
    owner: list[int | None] = [0] * nb
    parts: dict[int | None, list] = {-1: []}  # (mass, com, inertia about it) in owner's frame
    links: list = []
    entry_of: dict[int, int] = {}  # MuJoCo joint -> its entry in links
    for b in range(1, nb):
        p = mm.body_parentid[b]
        if b != root:
            H[b] = H[p] @ _pose(mujoco, mm.body_pos[b], mm.body_quat[b])
        parent = -1 if p == 0 or p == root else owner[p]
        if b == root:
            owner[b] = -1
        elif mm.body_jntnum[b] == 0:
            owner[b] = parent
            if p == 0:  # welded to the world: it does not move
                owner[b] = None
                continue
        else:
            for k in range(mm.body_jntnum[b]):
                j = mm.body_jntadr[b] + k
                a, pj = np.asarray(mm.jnt_axis[j], float), np.asarray(mm.jnt_pos[j], float)
                if mm.jnt_type[j] == J.mjJNT_HINGE:
                    A = np.r_[a, -np.cross(a, pj)]
                elif mm.jnt_type[j] == J.mjJNT_BALL:
                    A = None  # its centre, pj, goes to {i} below
                else:
                    A = np.r_[np.zeros(3), a]
                d = mm.jnt_dofadr[j]
                last = k == mm.body_jntnum[b] - 1
                entry = {
                    "name": bname(b) if last else f"{bname(b)}.{jname(j)}",
                    "joint": jname(j),
                    "parent": "base" if parent in (-1, None) else links[parent]["name"],
                    "H": H[b],
                    "A": A,
                }
                entry_of[j] = len(links)
                if A is None:
                    entry["center"] = pj
                    links.append(entry)
                    parts[len(links) - 1] = []
                    parent = len(links) - 1
                    continue
                if mm.dof_armature[d]:
                    entry["armature"] = float(mm.dof_armature[d])
                if mm.dof_damping[d]:
                    entry["viscous"] = float(mm.dof_damping[d])
                limit = _effort_limit(mujoco, mm, j)
                if limit:
                    entry["effort_limit"] = limit
                links.append(entry)
                parts[len(links) - 1] = []
                parent = len(links) - 1
            owner[b] = parent
        o = owner[b]
        if o is None:
            continue
        H_o = np.eye(4) if o == -1 else links[o]["H"]
        T_oc = lie.inv_se3(H_o) @ H[b] @ _pose(mujoco, mm.body_ipos[b], mm.body_iquat[b])
        R = T_oc[:3, :3]
        parts[o].append(
            (float(mm.body_mass[b]), T_oc[:3, 3].copy(), R @ np.diag(mm.body_inertia[b]) @ R.T)
        )
    if not links:
        raise RobotError("no hinge, slide or ball joint", source)
    out_links = []
    for k, entry in enumerate(links):
        mass, com, inertia = lumped_inertia(parts[k])
        T = np.eye(4)
        T[:3, 3] = com  # {i} at the centre of mass, the body's axes
        e = {key: v for key, v in entry.items() if key not in ("H", "A", "center")}
        e["M"] = (entry["H"] @ T).tolist()
        if entry["A"] is None:  # a ball joint about its centre, in {i}
            e["type"] = "ball"
            e["center"] = (entry["center"] - com).tolist()
        else:
            e["A"] = (lie.adjoint(lie.inv_se3(T)) @ entry["A"]).tolist()
        e["mass"] = mass
        e["inertia"] = inertia.tolist()
        out_links.append(e)
    mimic, closures, actuated = equalities
    for j, key in mimic.items():  # MuJoCo couples hinge and slide joints only
        out_links[entry_of[j]]["mimic"] = key
    frames, loops = [], []
    for loop, kind, ends in closures:
        pair = []
        for side, (b, X) in zip("ab", ends):
            o = None if b == 0 else owner[b]
            if o is None or o == -1:  # the world, a body welded to it, or the free body
                link, M_o = "base", np.eye(4)
            else:
                link, M_o = out_links[o]["name"], np.asarray(out_links[o]["M"])
            frame = f"{loop}_{side}"
            frames.append(
                {"name": frame, "link": link, "M": (lie.inv_se3(M_o) @ H[b] @ X).tolist()}
            )
            pair.append(frame)
        loops.append({"name": loop, "type": kind, "a": pair[0], "b": pair[1]})
    taken = {"base", bname(root), *(e["name"] for e in out_links), *(f["name"] for f in frames)}
    frames += _site_frames(mujoco, mm, owner, H, out_links, bool(free), taken, warnings)
    base_G = None
    if free:
        mass, com, inertia = lumped_inertia(parts[-1])
        T_cb = np.eye(4)
        T_cb[:3, 3] = -com
        Ad = lie.adjoint(T_cb)
        base_G = Ad.T @ lie.spatial_inertia(mass, inertia) @ Ad
    file = Path(source).name
    # The model's name (<mujoco model="...">) is the first of MuJoCo's names.
    model_name = bytes(mm.names[: mm.names.find(b"\0")]).decode("utf-8", "replace")
    desc: dict = {
        "name": name or model_name or Path(source).stem or "mjcf",
        "description": f"{file}: {len(links)} joint{'s' * (len(links) != 1)}"
        + (", floating base" if free else ""),
        "source": {"file": str(source), "format": "MJCF", "qpos0": [float(x) for x in mm.qpos0]},
        "gravity": [float(x) for x in mm.opt.gravity],
        "links": out_links,
    }
    if free and base_G is not None:
        desc["base"] = "floating"
        desc["base_link"] = {"name": bname(root), "G": base_G.tolist()}
    if frames:
        desc["frames"] = frames
    if loops:
        if not actuated:
            raise RobotError(
                "closed loops (equality connect or weld) need the actuated joints: the "
                "MJCF has no joint actuator to name them",
                source,
                "equality",
            )
        desc["loops"] = loops
        desc["actuated"] = actuated
    return desc, warnings


def _equalities(mujoco, mm, jname, warnings: list, source):
    """(mimic, closures, actuated) of the MJCF's active equality constraints: mimic[j] the
    ``mimic`` key of joint j (a joint equality with a linear polycoef: q_j = polycoef[0] +
    polycoef[1] q_master, q counting from qpos0 as rnea's does), closures (name, "point"
    or "weld", ((body, X), (body, X))) each frame X (4, 4) in its MuJoCo body's frame,
    and the names of the joints with a joint actuator (the loops' actuated joints)."""
    E, O = mujoco.mjtEq, mujoco.mjtObj
    mimic: dict = {}
    closures: list = []
    for e in range(mm.neq):
        name = mm.equality(e).name or f"equality{e}"
        where = f"equality '{name}'"
        if not mm.eq_active0[e]:
            warnings.append(f"{where}: inactive at the start (active=false); left out")
            continue
        kind, data = int(mm.eq_type[e]), np.asarray(mm.eq_data[e], dtype=np.float64)
        o1, o2 = int(mm.eq_obj1id[e]), int(mm.eq_obj2id[e])
        if kind == int(E.mjEQ_JOINT):
            if o2 < 0:
                raise RobotError(
                    "a joint equality without joint2 holds the joint still: remove the "
                    "joint from its body instead, or give the equality a joint2",
                    source,
                    where,
                )
            if np.any(data[2:5]):
                raise RobotError(
                    "polycoef has quadratic or higher terms: a mimic joint is linear "
                    "(q = polycoef[0] + polycoef[1] q_joint2)",
                    source,
                    where,
                )
            if o1 in mimic:
                raise RobotError(f"joint '{jname(o1)}' follows two joints", source, where)
            mimic[o1] = {"joint": jname(o2), "multiplier": float(data[1]), "offset": float(data[0])}
        elif kind in (int(E.mjEQ_CONNECT), int(E.mjEQ_WELD)):
            weld = kind == int(E.mjEQ_WELD)
            if int(mm.eq_objtype[e]) == int(O.mjOBJ_SITE):
                ends = [(int(mm.site_bodyid[s]), _site_pose(mujoco, mm, s, weld)) for s in (o1, o2)]
            else:
                # connect: the anchor in body1 (data[0:3]) and the same point in body2
                # (data[3:6], MuJoCo's at qpos0); weld: body2's anchor (data[0:3]) and
                # that point in body1 (data[3:6]) with body2's axes there (data[6:10]).
                X1, X2 = np.eye(4), np.eye(4)
                if weld:
                    X1 = _pose(mujoco, data[3:6], data[6:10])
                    X2[:3, 3] = data[0:3]
                else:
                    X1[:3, 3], X2[:3, 3] = data[0:3], data[3:6]
                ends = [(o1, X1), (o2, X2)]
            if weld and data[10] != 1.0:
                warnings.append(
                    f"{where}: torquescale {data[10]:g} is left out (a weld holds the frames "
                    "together, force and moment alike)"
                )
            closures.append((name, "weld" if weld else "point", ends))
        else:
            raise RobotError(
                "only joint, connect and weld equality constraints are supported", source, where
            )
    actuated = []
    for a in range(mm.nu):
        if mm.actuator_trntype[a] == mujoco.mjtTrn.mjTRN_JOINT:
            actuated.append(jname(int(mm.actuator_trnid[a, 0])))
    return mimic, closures, list(dict.fromkeys(actuated))


def _site_frames(mujoco, mm, owner, H, out_links, floating: bool, taken: set, warnings):
    """The named sites as ``frames`` entries {name, link, M} (``link`` as the loops'
    frames; the YAML's ``parent``): M (4, 4) the site's frame in its link's {i} (a body
    welded to its parent moves with the parent's link: the poses composed), link ``base``
    for a site on the world or a body welded to it (fixed base: M in {0}) or on the free
    body or one welded to it (M in {b}). ``taken`` (the links', the base's and the
    loops' frames' names) grows with each; a site named like one of them is renamed
    ``<name>_site`` (``<name>_site2``, ... past the names taken and the other sites'; a
    warning). Unnamed sites are left out, and so are world sites of a
    floating robot (they do not move with it; a warning)."""
    out = []
    own = {mm.site(s).name for s in range(mm.nsite)}  # a new name takes no other site's
    for s in range(mm.nsite):
        name = mm.site(s).name
        if not name:
            continue
        b = int(mm.site_bodyid[s])
        o = None if b == 0 else owner[b]
        if o is None and floating:
            warnings.append(
                f"site '{name}': on the world, not on the floating robot; left out of the frames"
            )
            continue
        frame = name
        k = 1
        while frame in taken or (frame != name and frame in own):
            frame = f"{name}_site" if k == 1 else f"{name}_site{k}"
            k += 1
        if frame != name:
            warnings.append(f"site '{name}': the name is taken (a link or frame); frame '{frame}'")
        taken.add(frame)
        if o is None or o == -1:  # {0} of a fixed base (H[0] the identity), {b} of a floating one
            parent, M_o = "base", np.eye(4)
        else:
            parent, M_o = out_links[o]["name"], np.asarray(out_links[o]["M"])
        X = H[b] @ _site_pose(mujoco, mm, s, True)
        out.append({"name": frame, "link": parent, "M": (lie.inv_se3(M_o) @ X).tolist()})
    return out


def _site_pose(mujoco, mm, s: int, full: bool) -> np.ndarray:
    """Site s's frame in its body's frame (its position only when not ``full``)."""
    X = _pose(mujoco, mm.site_pos[s], mm.site_quat[s])
    if not full:
        X[:3, :3] = np.eye(3)
    return X


def _effort_limit(mujoco, mm, j: int) -> float | None:
    """The largest |generalised force| the actuators can put on joint ``j`` (None: no
    limit known; see the module's docstring)."""
    if getattr(mm, "jnt_actfrclimited", None) is not None and mm.jnt_actfrclimited[j]:
        return float(np.abs(mm.jnt_actfrcrange[j]).max()) or None
    total, any_ = 0.0, False
    for a in range(mm.nu):
        if mm.actuator_trntype[a] != mujoco.mjtTrn.mjTRN_JOINT or mm.actuator_trnid[a, 0] != j:
            continue
        any_ = True
        gear = abs(float(mm.actuator_gear[a, 0]))
        motor = (
            mm.actuator_dyntype[a] == mujoco.mjtDyn.mjDYN_NONE
            and mm.actuator_gaintype[a] == mujoco.mjtGain.mjGAIN_FIXED
            and mm.actuator_biastype[a] == mujoco.mjtBias.mjBIAS_NONE
        )
        if mm.actuator_forcelimited[a]:
            total += gear * float(np.abs(mm.actuator_forcerange[a]).max())
        elif motor and mm.actuator_ctrllimited[a]:
            total += (
                gear
                * abs(float(mm.actuator_gainprm[a, 0]))
                * float(np.abs(mm.actuator_ctrlrange[a]).max())
            )
        else:
            return None
    return total if any_ and total > 0 else None


def model_from_mjcf(path, source: str | None = None):
    """A :class:`rnea.Model` of an MJCF file, the importer's warnings among its own."""
    from .urdf import imported_model

    d, warnings = import_mjcf(path, source)
    return imported_model(d, warnings, source or str(path), "body")


def is_mjcf(text: str) -> bool:
    """An XML text whose root element is <mujoco> (after a byte-order mark, the XML
    declaration, comments of any length, processing instructions and a doctype)."""
    from .files import xml_root

    return xml_root(text) == "mujoco"


def referenced_files(path) -> list[str]:
    """The files the MJCF ``path`` pulls in: ``<include>``d files (recursively) and the
    ``file`` of its meshes, height fields, skins and textures, as MuJoCo resolves them
    (relative to the main file's directory; assets under ``meshdir``, ``texturedir`` or
    ``assetdir``). Inputs of a command, like ``path`` itself."""
    import os
    import xml.etree.ElementTree as ET

    top = os.path.dirname(os.path.abspath(path))
    found: list[str] = []
    todo, dirs = [os.path.abspath(path)], {}
    while todo and len(found) < 10000:
        name = todo.pop()
        try:
            root = ET.parse(name).getroot()
        except (OSError, ET.ParseError):
            continue
        for el in root.iter("compiler"):
            for key in ("assetdir", "meshdir", "texturedir"):
                value = el.get(key)
                if value is not None:
                    dirs[key] = value
        for el in root.iter():
            f = el.get("file")
            if not f:
                continue
            if el.tag == "include":
                p = os.path.join(top, f)
                if not os.path.exists(p):
                    p = os.path.join(os.path.dirname(name), f)
                if p not in found:
                    found.append(p)
                    todo.append(p)
                continue
            sub = dirs.get(
                "texturedir" if el.tag == "texture" else "meshdir", dirs.get("assetdir", "")
            )
            found.append(os.path.join(top, sub, f))
    return list(dict.fromkeys(found))


__all__ = ["import_mjcf", "is_mjcf", "model_from_mjcf"]
