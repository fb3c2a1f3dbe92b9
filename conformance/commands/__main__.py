"""``python -m conformance.commands`` is ``litmus``."""

import sys

from conformance.commands import main

sys.exit(main())
