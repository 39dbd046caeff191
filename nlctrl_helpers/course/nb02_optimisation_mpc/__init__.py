"""Notebook 02, optimisation and MPC (notes 2): models, panels, exercises, errata.

Examples
--------
>>> from nlctrl_helpers.course import nb02_optimisation_mpc as nb
>>> nb.inverted_pendulum.__module__
'nlctrl_helpers.course.nb02_optimisation_mpc.discrete_plants'
"""

from nlctrl_helpers._lazy import attach

# what the notebook uses, by module (relative: this folder); loaded on first use
_EXPORTS = {
    ".discrete_plants": ["inverted_pendulum"],
    ".exercises": [
        "check_closed_loop_factor",
        "check_horizon_cost",
        "check_min_horizon",
        "check_printed_cost_effect",
        "horizon_cost_problem",
        "PRINTED_COST_OPTIONS",
    ],
    ".linear_quadratic": ["finite_horizon_lq", "horizon_stability", "linear_feedback", "lqr"],
    ".mpc": ["run_mpc", "solve_time_study"],
    ".mpc_panels": ["mpc_panel", "optimal_control_panel"],
    ".optimal_control": ["FiniteHorizonProblem", "verify_optimality"],
    "nlctrl_helpers.core.simulation": ["iterate_map"],
    "nlctrl_helpers.core.systems": ["SymbolicSystem"],
    "nlctrl_helpers.errata": ["show_erratum"],
}

__getattr__, __dir__, __all__ = attach(__name__, _EXPORTS)
