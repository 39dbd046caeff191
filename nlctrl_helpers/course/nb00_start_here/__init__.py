"""Notebook 00, start here (no notes section): models, panels, exercises, errata.

The notebook imports this folder once and calls everything through it::

    from nlctrl_helpers.course import nb00_start_here as nb

This module re-exports exactly what the notebook (and its solutions notebook) use, from
this folder's modules and from ``core``, ``widgets``, ``grading`` and the shared errata;
each name is imported on first use, so the import itself is light.

Examples
--------
>>> from nlctrl_helpers.course import nb00_start_here as nb
>>> nb.oscillator_panel.__module__
'nlctrl_helpers.course.nb00_start_here.start_here'
"""

from nlctrl_helpers._lazy import attach

# module -> names the notebook uses from it (relative modules are in this folder)
_EXPORTS = {
    ".exercises": ["check_vdot_cubic"],
    ".start_here": ["oscillator_panel"],
    "nlctrl_helpers.core.lyapunov": ["solve_continuous_lyapunov"],
    "nlctrl_helpers.errata": ["show_erratum"],
    "nlctrl_helpers.tools.environment": ["environment_report"],
}

__getattr__, __dir__, __all__ = attach(__name__, _EXPORTS)
