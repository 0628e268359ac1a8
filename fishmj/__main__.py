"""``python -m fishmj`` is the ``fishmj`` command."""

import sys

from fishmj.cli import main

sys.exit(main())
