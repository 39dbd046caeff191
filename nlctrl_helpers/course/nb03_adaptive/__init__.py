"""Notebook 03, adaptive control (notes 3): models, panels, exercises, errata.

Examples
--------
>>> from nlctrl_helpers.course import nb03_adaptive as nb
>>> nb.mrac_panel.__module__
'nlctrl_helpers.course.nb03_adaptive.adaptive_panels'
"""

from nlctrl_helpers._lazy import attach

# what the notebook uses, by module (relative: this folder); loaded on first use
_EXPORTS = {
    ".adaptive_panels": ["mrac_panel", "scheduling_panel", "second_order_panel"],
    ".adaptive_plant": ["ideal_parameters", "second_order_symbols", "T"],
    ".block_diagrams": ["figure", "FIGURES"],
    ".estimation": ["batch_least_squares", "RecursiveLeastSquares"],
    ".exercises": [
        "a1",
        "a2",
        "check_filtered_input",
        "check_ideal_parameters",
        "check_ldot",
        "check_lyapunov_conclusion",
        "check_schedule_gain",
        "check_threshold_scaling",
        "e",
        "gamma",
        "r",
        "s",
    ],
    ".filtered_gradient": [
        "filtered_gradient_system",
        "filtered_parametrisation",
        "initial_state",
        "LAWS",
    ],
    ".gain_scheduling": [
        "Airframe",
        "design_gains",
        "DESIGN_POINTS",
        "fly",
        "frozen_growth_rate",
        "tracking_rms",
    ],
    ".indirect_adaptive": ["simulate_indirect", "zoh_first_order"],
    ".mit_rule": [
        "classify_run",
        "floquet_multiplier",
        "mit_rule_system",
        "mit_rule_threshold",
        "sensitivity_transfer_functions",
    ],
    ".mrac": [
        "first_order_mrac",
        "lyapunov_values",
        "model_matrix_lyapunov",
        "mrac_lyapunov",
        "mrac_symbols",
        "second_order_lyapunov_mrac",
    ],
    "nlctrl_helpers.core.lyapunov": ["lie_derivative"],
    "nlctrl_helpers.core.simulation": ["simulate"],
    "nlctrl_helpers.errata": ["for_section", "show_erratum"],
    "nlctrl_helpers.widgets.plots": ["plot_time_response"],
}

__getattr__, __dir__, __all__ = attach(__name__, _EXPORTS)
