# Source me (bash): `source scripts/env.sh`
#
# Puts on PATH: the venv, the built workspace (ros2_ws/install) and a `ros2`
# command: the real ros2cli where one exists (a system Jazzy install), else
# the project's compatible fallback (scripts/ros2cli/). Exports
# ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST unless you set it yourself, so DDS
# discovery never leaves this machine by accident, and ROS_DOMAIN_ID=42 (the
# orchestrator's default) unless you set one.
#
# Run scripts/setup.sh first; this file only sets variables.

if [ -n "${BASH_SOURCE[0]:-}" ]; then
    _lls_root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
else
    _lls_root="$(cd "$(dirname "$0")/.." && pwd)"
fi

export ROS_AUTOMATIC_DISCOVERY_RANGE="${ROS_AUTOMATIC_DISCOVERY_RANGE:-LOCALHOST}"
# The project's own domain (run_stack.sh uses the same default), unless set.
export ROS_DOMAIN_ID="${ROS_DOMAIN_ID:-42}"
export LLS_ROOT="$_lls_root"

if [ ! -f "$_lls_root/ros2_ws/install/setup.bash" ]; then
    echo "env.sh: the workspace is not built; run scripts/setup.sh first" >&2
    unset _lls_root
    return 1 2>/dev/null || exit 1
fi

_lls_system_ros="${LLS_SYSTEM_ROS_SETUP:-/opt/ros/jazzy/setup.bash}"
if [ -f "$_lls_system_ros" ]; then
    # shellcheck disable=SC1090
    source "$_lls_system_ros"
fi

# The venv first, so its python (with the wheels or the plain deps) runs
# every node; then the workspace overlay.
export VIRTUAL_ENV="$_lls_root/.venv"
case ":$PATH:" in *":$VIRTUAL_ENV/bin:"*) ;; *) export PATH="$VIRTUAL_ENV/bin:$PATH" ;; esac
if [ ! -f "$_lls_system_ros" ]; then
    # PyPI mode: the wheels install their share/ and lib/ into the venv.
    case ":${AMENT_PREFIX_PATH:-}:" in *":$VIRTUAL_ENV:"*) ;; *)
        export AMENT_PREFIX_PATH="$VIRTUAL_ENV${AMENT_PREFIX_PATH:+:$AMENT_PREFIX_PATH}" ;; esac
    case ":${CMAKE_PREFIX_PATH:-}:" in *":$VIRTUAL_ENV:"*) ;; *)
        export CMAKE_PREFIX_PATH="$VIRTUAL_ENV${CMAKE_PREFIX_PATH:+:$CMAKE_PREFIX_PATH}" ;; esac
fi
# shellcheck disable=SC1091
source "$_lls_root/ros2_ws/install/setup.bash"

# The `ros2` command: the real one if the system has it, else the fallback.
if ! command -v ros2 >/dev/null 2>&1 || [ "$(command -v ros2)" = "$_lls_root/scripts/ros2cli/bin/ros2" ]; then
    case ":$PATH:" in *":$_lls_root/scripts/ros2cli/bin:"*) ;; *)
        export PATH="$_lls_root/scripts/ros2cli/bin:$PATH" ;; esac
    export LLS_ROS2_CLI=fallback
else
    export LLS_ROS2_CLI=system
fi

unset _lls_root _lls_system_ros
