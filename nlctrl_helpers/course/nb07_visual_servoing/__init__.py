"""Notebook 07, visual servoing (notes 4.6.4): models, panels, exercises, errata.

Examples
--------
>>> from nlctrl_helpers.course import nb07_visual_servoing as nb
>>> nb.gamma_panel.__module__
'nlctrl_helpers.course.nb07_visual_servoing.servo_panels'
"""

from nlctrl_helpers._lazy import attach

# what the notebook uses, by module (relative: this folder); loaded on first use
_EXPORTS = {
    ".camera_pose": ["Pose"],
    ".exercises": [
        "check_best_gamma",
        "check_lyapunov_ratio",
        "check_noise_variance",
        "check_translation_partition",
        "check_uncontrolled_dimension",
        "check_wrap",
    ],
    ".servo_panels": ["gamma_panel", "initial_pose", "robustness_panel", "servo_panel"],
    ".servo_plots": ["plot_error_norms", "plot_servo_run"],
    ".servoing": [
        "linear_feature_model",
        "noise_floor",
        "notes_best_gamma",
        "pinv_control",
        "range_projector",
        "simulate_servo",
        "stable_gamma_limit",
        "target_points",
    ],
    ".spherical_camera": [
        "condition_number",
        "feature_error",
        "finite_difference_jacobian",
        "image_jacobian",
        "jacobian_partitions",
        "JACOBIAN_SYMBOLS",
        "points_from_features",
        "project",
    ],
    "nlctrl_helpers.core.lyapunov": ["difference"],
    "nlctrl_helpers.core.simulation": ["iterate_map"],
    "nlctrl_helpers.errata": ["show_erratum"],
}

__getattr__, __dir__, __all__ = attach(__name__, _EXPORTS)
