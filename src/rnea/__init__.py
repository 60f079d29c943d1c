"""rnea: robot inverse dynamics by the recursive Newton–Euler algorithm.

    import rnea
    model = rnea.load_robot("ur5")                      # built-in name, or a YAML/URDF path
    tau = rnea.inverse_dynamics(model, q, qd, qdd)      # (N, n) -> (N, n); (n,) -> (n,)
    r = rnea.newton_euler(model, q, qd, qdd, ftip)      # r.tau, r.T, r.V, r.Vdot, r.F
    M = rnea.mass_matrix(model, q)                      # (N, n, n); also gravity_torques,
    qdd = rnea.forward_dynamics(model, q, qd, tau)      # bias_torques, tip_torques, simulate

Conventions: twists (w, v), wrenches (m, f), frames {i} at the link centres of mass, gravity
entered as the base acceleration Vdot_0 = (0, -gravity), F_tip applied by the end-effector
to the environment and expressed in {n+1}.
"""

from .dynamics import BaseState, NewtonEuler, inverse_dynamics, newton_euler
from .derived import (Simulation, bias_torques, forward_dynamics, friction_torques,
                      gravity_torques, mass_matrix, simulate, tip_torques)
from .errors import RneaError, RobotError, TrajectoryError
from .model import Model, from_dict, parse_yaml
from .robots import builtin_names, load_robot

__version__ = "0.1.0"

__all__ = ["BaseState", "Model", "NewtonEuler", "RneaError", "RobotError", "TrajectoryError",
           "builtin_names", "from_dict", "inverse_dynamics", "load_robot", "newton_euler",
           "parse_yaml", "Simulation", "bias_torques", "forward_dynamics", "friction_torques",
           "gravity_torques", "mass_matrix", "simulate", "tip_torques"]
