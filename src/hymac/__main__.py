"""``python -m hymac`` runs the CLI."""

import sys

from hymac.cli import main

sys.exit(main())
