"""Exercise checkers of the course notebooks, one module per notebook (``nb03.py``, ...).

The expected answers live here, not in the notebooks, so reading a notebook does not give
them away; the checkers never print them.

Examples
--------
>>> import nlctrl_helpers.exercises
>>> nlctrl_helpers.exercises.__name__
'nlctrl_helpers.exercises'
"""
