"""Notebook 00, start here (no notes section): models, panels, exercises, errata.

Examples
--------
>>> from nlctrl_helpers.course import nb00_start_here as nb
>>> nb.oscillator_panel.__module__
'nlctrl_helpers.course.nb00_start_here.start_here'
"""

from nlctrl_helpers._lazy import attach

# what the notebook uses, by module (relative: this folder); loaded on first use
_EXPORTS = {
    ".exercises": ["check_vdot_cubic"],
    ".start_here": ["oscillator_panel"],
    "nlctrl_helpers.core.lyapunov": ["solve_continuous_lyapunov"],
    "nlctrl_helpers.errata": ["show_erratum"],
    "nlctrl_helpers.tools.environment": ["environment_report"],
}

__getattr__, __dir__, __all__ = attach(__name__, _EXPORTS)
