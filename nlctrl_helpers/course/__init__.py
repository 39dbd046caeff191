"""One folder per course notebook: its models, panels, exercise checks and errata.

A notebook imports its folder once and calls everything through it::

    from nlctrl_helpers.course import nb05_backstepping as nb
    nb.design_backstepping(...)

Each folder's ``__init__`` lists in ``_EXPORTS`` exactly what its notebook (and
solutions notebook) use, from the folder's modules and from ``core``, ``widgets``,
``grading`` and the shared :mod:`nlctrl_helpers.errata`; each name is imported on
first use, so the import itself is light. A course folder never imports another one.

Importing any course folder also installs the "run the set-up cell first" note for a
notebook's ``NameError`` (:mod:`nlctrl_helpers.widgets.cell_order`; nothing outside IPython).
"""

from nlctrl_helpers.widgets.cell_order import install_cell_order_guard

install_cell_order_guard()
