"""rnea: robot inverse dynamics by the recursive Newton–Euler algorithm.

    import rnea
    model = rnea.load_robot("ur5")                      # built-in name, or a YAML/URDF path
    tau = rnea.inverse_dynamics(model, q, qd, qdd)      # (N, n) -> (N, n); (n,) -> (n,)
    r = rnea.newton_euler(model, q, qd, qdd, ftip)      # r.tau, r.T, r.V, r.Vdot, r.F
    M = rnea.mass_matrix(model, q)                      # (N, n, n); also gravity_torques,
    qdd = rnea.forward_dynamics(model, q, qd, tau)      # bias_torques, tip_torques, simulate
    Y = rnea.regressor(model, q, qd, qdd)               # (N, n, 10n): tau = Y @ parameters(model)
    out = rnea.torques(model, df)                       # a pandas/polars/pyarrow table in,
                                                        # the same kind out (rnea.jobs.frames)

Conventions: twists (w, v), wrenches (m, f), frames {i} at the link centres of mass, gravity
entered as the base acceleration Vdot_0 = (0, -gravity), F_tip applied by the end-effector
to the environment and expressed in {n+1}.

Layers, each a package that imports only from the ones above it in this list:

    rnea.errors, rnea.trajectory   the errors; a sample-trajectory generator
    rnea.model     robot descriptions: YAML, URDF import, built-in robots -> Model
    rnea.kernel    the recursion (reference Python, compiled C++) and the derived terms
    rnea.io        tables in and out: CSV/Parquet reading, writing, atomic outputs
    rnea.jobs      the streaming jobs behind the commands, batches of files, Dask
    rnea.explain   explanations, symbolic equations, plots
    rnea.cli       the command line, one module per command
"""

from typing import TYPE_CHECKING

__version__ = "0.1.0"

#: Each public name and the module that defines it, imported on first use: ``import rnea``
#: loads nothing heavy (the command line sets up the process before numpy loads).
_API = {
    "RneaError": "errors",
    "RobotError": "errors",
    "TrajectoryError": "errors",
    "Model": "model",
    "builtin_names": "model",
    "from_dict": "model",
    "load_robot": "model",
    "parse_yaml": "model",
    "Frame": "model.frames",
    "with_gravity": "model.edit",
    "with_payload": "model.edit",
    "effort_scale": "model.transmission",
    "BaseState": "kernel.dynamics",
    "NewtonEuler": "kernel.dynamics",
    "inverse_dynamics": "kernel.dynamics",
    "newton_euler": "kernel.dynamics",
    "Simulation": "kernel.terms",
    "bias_torques": "kernel.terms",
    "forward_dynamics": "kernel.terms",
    "friction_torques": "kernel.terms",
    "gravity_torques": "kernel.terms",
    "mass_matrix": "kernel.terms",
    "simulate": "kernel.terms",
    "tip_torques": "kernel.terms",
    "CenterOfMass": "kernel.kinematics",
    "center_of_mass": "kernel.kinematics",
    "Contact": "kernel.contacts",
    "ContactResult": "kernel.contacts",
    "contact_wrenches": "kernel.contacts",
    "centroidal_map": "kernel.kinematics",
    "centroidal_momentum": "kernel.kinematics",
    "frame_accelerations": "kernel.kinematics",
    "frame_jacobians": "kernel.kinematics",
    "frame_placements": "kernel.kinematics",
    "frame_poses": "kernel.kinematics",
    "frame_velocities": "kernel.kinematics",
    "ClosedLoopTorques": "kernel.loops",
    "closed_loop_torques": "kernel.loops",
    "Derivatives": "kernel.derivatives",
    "id_derivatives": "kernel.derivatives",
    "parameter_names": "kernel.regressor",
    "parameters": "kernel.regressor",
    "regressor": "kernel.regressor",
    "friction_terms": "kernel.regressor",
    "known_joint_torques": "kernel.regressor",
    # The table commands on pandas, polars and pyarrow tables (they bring the jobs layer).
    "torques": "jobs.frames",
    "mass_matrix_table": "jobs.frames",
    "gravity_table": "jobs.frames",
    "bias_table": "jobs.frames",
    "tip_forces_table": "jobs.frames",
    "forward_table": "jobs.frames",
    "kinematics_table": "jobs.frames",
    "simulate_table": "jobs.frames",
}
_LAYERS = ("errors", "trajectory", "model", "kernel", "io", "jobs", "explain", "cli")

if TYPE_CHECKING:  # the same names for type checkers and the API documentation
    from .errors import RneaError, RobotError, TrajectoryError
    from .jobs.frames import (
        bias_table,
        forward_table,
        gravity_table,
        kinematics_table,
        mass_matrix_table,
        simulate_table,
        tip_forces_table,
        torques,
    )
    from .kernel.contacts import Contact, ContactResult, contact_wrenches
    from .kernel.derivatives import Derivatives, id_derivatives
    from .kernel.dynamics import BaseState, NewtonEuler, inverse_dynamics, newton_euler
    from .kernel.kinematics import (
        CenterOfMass,
        center_of_mass,
        centroidal_map,
        centroidal_momentum,
        frame_accelerations,
        frame_jacobians,
        frame_placements,
        frame_poses,
        frame_velocities,
    )
    from .kernel.loops import ClosedLoopTorques, closed_loop_torques
    from .kernel.regressor import (
        friction_terms,
        known_joint_torques,
        parameter_names,
        parameters,
        regressor,
    )
    from .kernel.terms import (
        Simulation,
        bias_torques,
        forward_dynamics,
        friction_torques,
        gravity_torques,
        mass_matrix,
        simulate,
        tip_torques,
    )
    from .model import Model, builtin_names, from_dict, load_robot, parse_yaml
    from .model.edit import with_gravity, with_payload
    from .model.frames import Frame
    from .model.transmission import effort_scale


def __getattr__(name):
    import importlib

    if name in _LAYERS:
        return importlib.import_module(f".{name}", __name__)
    module = _API.get(name)
    if module is None:
        raise AttributeError(f"module 'rnea' has no attribute {name!r}")
    value = getattr(importlib.import_module(f".{module}", __name__), name)
    globals()[name] = value
    return value


def __dir__():
    return sorted(set(globals()) | set(_API) | set(_LAYERS))


__all__ = [
    "BaseState",
    "CenterOfMass",
    "ClosedLoopTorques",
    "Contact",
    "ContactResult",
    "Derivatives",
    "Frame",
    "Model",
    "NewtonEuler",
    "RneaError",
    "RobotError",
    "Simulation",
    "TrajectoryError",
    "bias_table",
    "bias_torques",
    "builtin_names",
    "center_of_mass",
    "centroidal_map",
    "centroidal_momentum",
    "closed_loop_torques",
    "contact_wrenches",
    "effort_scale",
    "forward_dynamics",
    "forward_table",
    "frame_accelerations",
    "frame_jacobians",
    "frame_placements",
    "frame_poses",
    "frame_velocities",
    "friction_terms",
    "friction_torques",
    "from_dict",
    "gravity_table",
    "gravity_torques",
    "id_derivatives",
    "inverse_dynamics",
    "kinematics_table",
    "known_joint_torques",
    "load_robot",
    "mass_matrix",
    "mass_matrix_table",
    "newton_euler",
    "parameter_names",
    "parameters",
    "parse_yaml",
    "regressor",
    "simulate",
    "simulate_table",
    "tip_forces_table",
    "tip_torques",
    "torques",
    "with_gravity",
    "with_payload",
]
