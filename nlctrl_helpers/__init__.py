"""Helpers for the nlctrl nonlinear-control course notebooks.

The package is imported by every notebook, so it stays light: submodules load on
first attribute access (``nlctrl_helpers.simulate`` imports
:mod:`nlctrl_helpers.core.simulation` then), and python-control is only imported by the
functions that need it.

Every public name, with its signature and one line, is listed in ``api.md`` (generated
by ``python -m nlctrl_helpers api``).

Examples
--------
>>> import nlctrl_helpers as nh
>>> nh.__version__
'0.1.0'
"""

from __future__ import annotations

import importlib

__version__ = "0.1.0"

# name -> (module, attribute); modules are imported lazily on first access.
_PUBLIC = {
    "Parameter": ("core.systems", "Parameter"),
    "SymbolicSystem": ("core.systems", "SymbolicSystem"),
    "Trajectory": ("core.simulation", "Trajectory"),
    "simulate": ("core.simulation", "simulate"),
    "simulate_batch": ("core.simulation", "simulate_batch"),
    "simulate_sampled": ("core.simulation", "simulate_sampled"),
    "iterate_map": ("core.simulation", "iterate_map"),
    "Panel": ("widgets.panels", "Panel"),
    "plot_time_response": ("widgets.plots", "plot_time_response"),
    "plot_phase_portrait": ("widgets.plots", "plot_phase_portrait"),
    "lie_derivative": ("core.lyapunov", "lie_derivative"),
    "check_definite": ("core.lyapunov", "check_definite"),
    "solve_continuous_lyapunov": ("core.lyapunov", "solve_continuous_lyapunov"),
    "solve_discrete_lyapunov": ("core.lyapunov", "solve_discrete_lyapunov"),
    "check_identity": ("core.symbolic", "check_identity"),
    "show_erratum": ("errata", "show_erratum"),
    # analysis of systems beyond the notes (issue 20); the API page is api.md
    "equilibria": ("core.analysis", "equilibria"),
    "classify": ("core.analysis", "classify"),
    "lasalle": ("core.analysis", "lasalle"),
    "phase_portrait": ("widgets.phase_portrait", "phase_portrait"),
    "difference": ("core.lyapunov", "difference"),
    "quadratic_lyapunov": ("core.lyapunov", "quadratic_lyapunov"),
    "jacobian_at": ("core.lyapunov", "jacobian_at"),
    "decrease_region_estimate": ("core.lyapunov", "decrease_region_estimate"),
    "region_of_attraction_estimate": ("core.lyapunov", "decrease_region_estimate"),
    "bounded_simplify": ("core.symbolic", "bounded_simplify"),
    "change_of_variables": ("core.symbolic", "change_of_variables"),
    "design_strict_feedback": ("core.backstepping", "design_strict_feedback"),
}


def __getattr__(name: str):
    """Import public names and submodules on first use."""
    if name in _PUBLIC:
        module_name, attr = _PUBLIC[name]
        value = getattr(importlib.import_module(f"{__name__}.{module_name}"), attr)
    elif not name.startswith("_"):
        try:
            value = importlib.import_module(f"{__name__}.{name}")
        except ModuleNotFoundError as exc:
            if exc.name != f"{__name__}.{name}":
                raise
            raise AttributeError(f"module {__name__!r} has no attribute {name!r}") from None
    else:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    globals()[name] = value
    return value


def __dir__():
    return sorted(set(globals()) | set(_PUBLIC))
