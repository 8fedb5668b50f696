#!/usr/bin/env bash
# Run every test of the LLS runner stack: set the workspace up (idempotent),
# then pytest over tests/ (system tests: real nodes, real CLI) and each
# package's own tests (ros2_ws/src/*/test: pure cores, no ROS needed).
#
# Usage: scripts/test.sh [pytest args...]   e.g. scripts/test.sh -k leg_angle -x
# Exits non-zero on any failure, and when no test ran at all.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"

"$ROOT/scripts/setup.sh"

# DDS on loopback only, and a domain of our own; tests that start nodes
# pick a unique ROS_DOMAIN_ID each (tests/conftest.py).
export ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST
export ROS_DOMAIN_ID="${ROS_DOMAIN_ID:-101}"
export MUJOCO_GL="${MUJOCO_GL:-egl}"
export MPLBACKEND=Agg
set +u
# shellcheck disable=SC1091
source "$ROOT/scripts/env.sh"
set -u

cd "$ROOT"
echo "==> pytest"
set +e
python -m pytest "$@"
rc=$?
set -e
if [ $rc -eq 5 ]; then
    echo "test.sh: pytest collected no tests: that is a failure here" >&2
    exit 1
fi
exit $rc
