"""Tools around the notebooks: command line, HTML book, personal copies, environment check.

:mod:`.cli` (``python -m nlctrl_helpers``), :mod:`.publish` (HTML book and errata page),
:mod:`.mycopy` (personal copies) and :mod:`.environment` (the environment report).
"""
