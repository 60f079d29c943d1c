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

from .errors import RneaError, RobotError, TrajectoryError
from .kernel.derivatives import Derivatives, id_derivatives
from .kernel.dynamics import BaseState, NewtonEuler, inverse_dynamics, newton_euler
from .kernel.regressor import parameter_names, parameters, regressor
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

__version__ = "0.1.0"

#: The table commands on pandas, polars and pyarrow tables (rnea.jobs.frames), imported on
#: first use (they bring the jobs layer, and pyarrow).
_TABLE_FUNCTIONS = ("torques", "mass_matrix_table", "gravity_table", "bias_table",
                    "tip_forces_table", "forward_table", "simulate_table")


def __getattr__(name):
    if name in _TABLE_FUNCTIONS:
        from .jobs import frames

        return getattr(frames, name)
    raise AttributeError(f"module 'rnea' has no attribute {name!r}")


__all__ = ["BaseState", "Model", "NewtonEuler", "RneaError", "RobotError", "TrajectoryError",
           "builtin_names", "from_dict", "inverse_dynamics", "load_robot", "newton_euler",
           "parse_yaml", "Simulation", "bias_torques", "forward_dynamics", "friction_torques",
           "gravity_torques", "mass_matrix", "simulate", "tip_torques", "with_gravity",
           "with_payload", "regressor", "parameters", "parameter_names", *_TABLE_FUNCTIONS]
__all__ += ["Derivatives", "id_derivatives"]
