"""``python -m lls_sim.mujoco_model run --speed 1.0 --duration 20 --plot out/``."""
import sys

from .cli import main

sys.exit(main())
