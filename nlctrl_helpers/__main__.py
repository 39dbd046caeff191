"""``python -m nlctrl_helpers``: the course's command line (see :mod:`nlctrl_helpers.tools.cli`)."""

import sys

from nlctrl_helpers.tools.cli import main

if __name__ == "__main__":
    sys.exit(main())
