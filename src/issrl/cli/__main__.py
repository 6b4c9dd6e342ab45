"""`python -m issrl.cli`: the `issrl` command."""

import sys

from issrl.cli import main

sys.exit(main())
