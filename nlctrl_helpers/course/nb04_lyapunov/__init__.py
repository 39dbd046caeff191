"""Notebook 04, Lyapunov stability (notes 4.1-4.5): models, panels, exercises, errata.

Examples
--------
>>> from nlctrl_helpers.course import nb04_lyapunov as nb
>>> nb.check_class_K.__module__
'nlctrl_helpers.course.nb04_lyapunov.comparison_functions'
"""

from nlctrl_helpers._lazy import attach

# what the notebook uses, by module (relative: this folder); loaded on first use
_EXPORTS = {
    ".comparison_functions": [
        "check_class_K",
        "check_class_K_infinity",
        "check_class_KL",
        "classify",
    ],
    ".discrete_stability": ["check_norm_argument", "power_norms"],
    ".exercises": [
        "check_class",
        "check_first_step",
        "check_jacobian",
        "check_lyapunov_P",
        "check_stability_type",
        "check_vdot",
        "CLASS_OPTIONS",
        "EXERCISE_A",
        "STABILITY_OPTIONS",
        "STEP_A",
    ],
    ".norms": ["equivalence_constants", "p_norm", "unit_ball_boundary"],
    ".regions": ["basin_grid", "inside_curve", "limit_cycle", "polygon_area"],
    ".stability_examples": [
        "cubic_decay",
        "cubic_oscillator",
        "damped_oscillator",
        "damped_pendulum",
        "fit_exponential_bound",
        "harmonic_oscillator",
        "linear_map",
        "local_cubic",
        "lyapunov_exponential_bound",
        "pendulum_lyapunov",
        "quadratic_escape",
        "reversed_van_der_pol",
        "saturating_map",
        "van_der_pol",
        "vinograd",
        "X",
        "X1",
        "X2",
    ],
    ".stability_panels": [
        "concepts_panel",
        "cubic_panel",
        "discrete_panel",
        "pendulum_panel",
        "region_panel",
    ],
    "nlctrl_helpers.core.lyapunov": [
        "check_definite",
        "decrease_region_estimate",
        "jacobian_at",
        "lie_derivative",
        "quadratic_lyapunov",
        "solve_continuous_lyapunov",
        "solve_discrete_lyapunov",
    ],
    "nlctrl_helpers.core.simulation": ["iterate_map", "simulate", "simulate_batch"],
    "nlctrl_helpers.core.symbolic": ["check_identity"],
    "nlctrl_helpers.core.systems": ["SymbolicSystem"],
    "nlctrl_helpers.errata": ["show_erratum"],
}

__getattr__, __dir__, __all__ = attach(__name__, _EXPORTS)
