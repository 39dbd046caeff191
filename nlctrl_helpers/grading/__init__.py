"""Exercise-check engine used by the course folders' ``exercises`` modules.

:mod:`.checks` builds the ``check_*`` functions; the expected answers stay in the
course folders, never in the notebooks.
"""
