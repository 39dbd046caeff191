"""Notebook 05, backstepping (notes 4.6.1-4.6.2): models, panels, exercises, errata.

Examples
--------
>>> from nlctrl_helpers.course import nb05_backstepping as nb
>>> nb.backstep_chain.__module__
'nlctrl_helpers.course.nb05_backstepping.backstepping'
"""

from nlctrl_helpers._lazy import attach

# what the notebook uses, by module (relative: this folder); loaded on first use
_EXPORTS = {
    ".backstepping": [
        "backstep_chain",
        "design_backstepping",
        "NOTES_GAINS",
        "NOTES_T_FINAL",
        "NOTES_X0",
        "saturate",
        "toy_design",
    ],
    ".backstepping_panels": ["response_panel", "saturation_panel"],
    ".exercises": [
        "check_control_law",
        "check_decay_rate",
        "check_equilibrium",
        "check_escape_time",
        "check_initial_effort",
        "check_virtual_control",
        "EFFORT_GAINS",
        "EQUILIBRIUM_OPTIONS",
        "ESCAPE_X0",
    ],
    ".ode_checks": ["compare_solvers", "escape_time"],
    "nlctrl_helpers.core.lyapunov": ["check_definite", "lie_derivative"],
    "nlctrl_helpers.core.simulation": ["simulate"],
    "nlctrl_helpers.core.symbolic": ["check_identity", "CoordinateChange"],
    "nlctrl_helpers.core.systems": ["Parameter"],
    "nlctrl_helpers.errata": ["all_errata", "errata_table", "show_erratum"],
    "nlctrl_helpers.widgets.plots": ["plot_time_response"],
}

__getattr__, __dir__, __all__ = attach(__name__, _EXPORTS)
