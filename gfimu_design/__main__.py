"""``python -m gfimu_design`` runs the CLI."""
import sys

from .cli import main

sys.exit(main())
