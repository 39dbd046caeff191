"""Notebook 01, beyond the nominal design (notes 1): models, panels, exercises, errata.

Examples
--------
>>> from nlctrl_helpers.course import nb01_beyond_nominal as nb
>>> nb.compare_architectures.__module__
'nlctrl_helpers.course.nb01_beyond_nominal.architectures'
"""

from nlctrl_helpers._lazy import attach

# what the notebook uses, by module (relative: this folder); loaded on first use
_EXPORTS = {
    ".architectures": ["compare_architectures", "DEFAULT_CASCADE", "DEFAULT_PID", "wind_scenario"],
    ".cascade": ["bandwidths", "CascadeGains", "critical_outer_gain", "vehicle_loop"],
    ".disturbances": ["sinusoid", "VEHICLE"],
    ".exercises": [
        "a",
        "A_TRIM",
        "b",
        "B_TRIM",
        "check_critical_damping_gain",
        "check_error_matrix",
        "check_feedforward_tf",
        "check_not_rejectable",
        "check_tracking_feedforward",
        "D",
        "K_TRIM",
        "r_k",
        "r_next",
        "s",
    ],
    ".feedback": [
        "bode_sensitivity_integral",
        "disturbance_cases",
        "pi_controller",
        "sensitivity_functions",
        "sensitivity_peak",
        "simulate_loop",
        "speed_loop",
        "speed_plant",
    ],
    ".feedforward": [
        "approximate_inverse",
        "exact_feedforward_signal",
        "example_plant",
        "feedforward_response",
        "inverse_obstacles",
    ],
    ".nominal_panels": [
        "cascade_panel",
        "disturbance_panel",
        "family_panel",
        "feedforward_panel",
        "sensitivity_panel",
        "tracking_panel",
    ],
    ".performance": ["performance_table"],
    ".tracking": [
        "curve_reference",
        "error_dynamics",
        "feedforward_inputs",
        "planar_vehicle",
        "track_reference",
        "trim_gain",
    ],
    ".uncertainty": ["response_family"],
    "nlctrl_helpers.errata": ["for_section"],
}

__getattr__, __dir__, __all__ = attach(__name__, _EXPORTS)
