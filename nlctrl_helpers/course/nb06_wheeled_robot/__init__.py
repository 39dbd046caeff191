"""Notebook 06, wheeled robot (notes 4.6.3): models, panels, exercises, errata.

Examples
--------
>>> from nlctrl_helpers.course import nb06_wheeled_robot as nb
>>> nb.limits_noise_panel.__module__
'nlctrl_helpers.course.nb06_wheeled_robot.robot_panels'
"""

from nlctrl_helpers._lazy import attach

# what the notebook uses, by module (relative: this folder); loaded on first use
_EXPORTS = {
    ".exercises": [
        "check_critical_gain",
        "check_turn_law",
        "check_turn_rate_function",
        "check_vdot_zero_set",
        "check_z2dot",
        "CRITICAL_GAIN_DATA",
    ],
    ".robot_panels": ["limits_noise_panel", "steering_panel"],
    ".robot_plots": ["plot_paths", "robot_animation"],
    ".unicycle": [
        "cartesian_model",
        "polar_model",
        "sinc",
        "to_polar",
        "U1",
        "UT",
        "wrap_angle",
        "Z1",
        "Z2",
        "Z3",
    ],
    ".unicycle_sim": [
        "lyapunov_along",
        "path_gap",
        "pose_error",
        "simulate_polar",
        "simulate_robot",
        "simulate_sampled_robot",
    ],
    ".unicycle_steering": [
        "angle_eigenvalues",
        "derive_turn_law",
        "LAMBDA",
        "lyapunov_derivative",
        "lyapunov_function",
        "polar_closed_loop",
        "steering_control",
        "steering_law",
    ],
    "nlctrl_helpers.core.simulation": ["simulate"],
    "nlctrl_helpers.core.symbolic": ["check_identity", "CoordinateChange"],
    "nlctrl_helpers.errata": ["show_erratum"],
}

__getattr__, __dir__, __all__ = attach(__name__, _EXPORTS)
