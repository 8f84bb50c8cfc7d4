"""``python -m crane_gym.cli``: the ``crane-gym`` command."""

import sys

from crane_gym.cli import main

sys.exit(main())
