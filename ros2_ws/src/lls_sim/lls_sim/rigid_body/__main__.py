"""``python -m lls_sim.rigid_body``: same as the ``lls_analysis`` console script."""
import sys

from .cli import main

sys.exit(main())
