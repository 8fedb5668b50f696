#!/usr/bin/env bash
# Run every test of the LLS runner stack: set the workspace up (idempotent),
# then pytest over each package's own tests (ros2_ws/src/*/test: pure cores, no ROS
# needed) and tests/ (system tests: real nodes, real CLI), in two phases (below).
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
# Two phases (conftest.py): the packages' unit tests, pure code, two at a time on
# the 2 cores (pytest-xdist, a file per worker, so module fixtures run once);
# then the system tests and the wall-clock ones alone, one at a time.
set +e
echo "==> pytest, phase 1 of 2: the packages' unit tests, two at a time"
LLS_TEST_PHASE=parallel python -m pytest -n 2 --dist loadfile "$@"
rc1=$?
echo "==> pytest, phase 2 of 2: the system tests and the wall-clock ones, one at a time"
LLS_TEST_PHASE=serial python -m pytest "$@"
rc2=$?
set -e
# 5: that phase selected no test (e.g. -k picked tests of the other phase only).
if [ $rc1 -eq 5 ] && [ $rc2 -eq 5 ]; then
    echo "test.sh: pytest collected no tests: that is a failure here" >&2
    exit 1
fi
for rc in $rc1 $rc2; do
    if [ $rc -ne 0 ] && [ $rc -ne 5 ]; then exit $rc; fi
done
exit 0
