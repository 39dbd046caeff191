"""Core of the course: models, symbolic tools, Lyapunov analysis, simulation.

Nothing here imports Jupyter (ipywidgets, ipympl, IPython): scripts, tests and
every notebook can use it. Submodules: :mod:`.systems`, :mod:`.symbolic`,
:mod:`.lyapunov`, :mod:`.simulation`, :mod:`.live` (fast runs for live panels),
:mod:`.analysis` (equilibria, classification, LaSalle), :mod:`.backstepping`
(strict-feedback designs) and private helpers (``_lti``, ``_validate``, ``_lambdify``,
``_batch_rk``, ``_blas_threads``).
"""
