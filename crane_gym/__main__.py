"""``python -m crane_gym``: the ``crane-gym`` command line."""

import sys

from crane_gym.cli import main

sys.exit(main())
