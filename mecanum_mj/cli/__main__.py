"""``python -m mecanum_mj.cli``: the ``mecanum-mj`` command line."""

import sys

from mecanum_mj.cli import main

sys.exit(main())
