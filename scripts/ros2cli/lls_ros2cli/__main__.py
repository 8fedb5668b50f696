"""Entry point: ``python -m lls_ros2cli`` (what bin/ros2 runs)."""
import sys

from lls_ros2cli.main import main

sys.exit(main())
