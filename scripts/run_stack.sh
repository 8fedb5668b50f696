#!/usr/bin/env bash
# Start the LLS runner's node graph and run it: the main job.
#
#   scripts/run_stack.sh [--backend mujoco|serial] [--port DEV] [--speed V]
#                        [--duration S] [--mode lockstep|realtime]
#                        [--speed-step T:V] [--yaw-rate R] [--yaw-rate-step T:R]
#                        [--course square|figure_eight[:SIZE]] [--record FILE.mcap|DIR]
#                        [--log-dir DIR] [--summary-json FILE] [--seed N]
#                        [--one-process | --separate | --composed] [--rt-priority auto|N|off]
#                        [--incline DEG [--heading DEG | --climb]] [--namespace NS]
#
#   --backend   mujoco (default: the MuJoCo robot) or serial (the real board,
#               or the board emulator, on --port DEV; real time only)
#   --speed     commanded forward speed [m/s] (default: the YAML files' 1.0)
#   --duration  robot time to run after arming [s] (default 20)
#   --mode      lockstep (default; deterministic) or realtime
#   --speed-step T:V   command V m/s at robot time T s
#   --yaw-rate  commanded yaw rate [rad/s], + counter-clockwise (a left turn),
#               on /cmd_vel angular.z (default 0: straight)
#   --yaw-rate-step T:R   command the yaw rate R rad/s at robot time T s; the
#               summary then gives the mean yaw rate after it (docs/turning.md)
#   --course    the path follower (lls_control path_follower) drives the robot
#               round a square of side SIZE m (default 2) or a figure eight of
#               two SIZE m wide circles on its odometry, and the run ends
#               where it says the course is done; the summary gives where the
#               robot ended by ground truth against its start and its odometry
#   --incline   run up a plane tilted by DEG degrees in [-90, 90] (negative:
#               down it): the bridge's MuJoCo plane, and the planner's gait
#               table from the rigid-body model on that incline, written to
#               the log directory (docs/slopes.md)
#   --heading   with --incline: the running direction from the uphill fall
#               line [deg] (0 up it, the default; 180 down it; 90 across it,
#               uphill on the right). Across it the planner keeps the level
#               gait table and its heading hold steers the legs apart by the
#               rigid-body traverse's steer (`lls_analysis steer`)
#   --climb     with --incline (uphill, 2.5-14 deg): the climbing design, a
#               30 mm crank with the stance hip's yaw hold and the climb's
#               stride feedback, identified for that incline into the log
#               directory (`lls_sim_run identify-climb`, ~4 s); it runs at
#               its gait's speed (docs/slopes.md, "The climbing design")
#   --namespace  run the whole graph under /NS (its topics, services and
#               /clock): two robots run side by side on one domain, each
#               with its own namespace (parameter files are keyed /**/<node>)
#   --record    record every topic to this MCAP file (Foxglove), or, for a
#               path not ending in .mcap, a rosbag2 bag folder (its .mcap
#               file and metadata.yaml, as ros2 bag record -s mcap writes)
#   --log-dir   where each node's log, summary.json and steps.csv go
#               (default out/run_<date>[_NS]_<unique>: one per run)
#   --one-process  the bridge and the four lls_control nodes in one process
#               (`ros2 run lls_sim graph`), as ros2_control's controller
#               manager holds its hardware and controllers: the plan exchange
#               of each touch-down stays inside the process. The default in
#               lockstep (it then steps 1.3x faster: docs/node_graph.md).
#               The five log to graph.log, each line tagged [node]; one
#               crash takes all five down
#   --separate  one process per node, each logging to NODE.log: the
#               default in real time (on the robot's host a node that dies
#               alone is a safe stop the bridge names)
#   --composed  the four lls_control nodes in one process (`controllers`),
#               the bridge apart
#               (every layout: the same nodes, topics and gait)
#   --rt-priority  SCHED_FIFO priority N (1-99) for the bridge and the
#               lls_control nodes (not the supervisor or recorder), as on a
#               robot's real-time computer: an event's plans reach the board
#               sooner under load. The gait does not need it (the 1 kHz servo
#               is on the board, or in the simulated board's own process).
#               auto (default): in real time 10 if this user may (chrt -f),
#               else off with a note; in lockstep off (a lockstep graph is
#               CPU-bound, at FIFO it would eat the kernel's real-time budget
#               of other tasks).
#
# Every node is started with `ros2 run` (the real CLI where it exists, else
# the project's fallback), with its YAML file from <pkg>/config, and logs to
# its own file in the log directory (those of one process to one file). The
# supervisor node arms the bridge once the graph is up, ends the run after
# --duration seconds of robot time and prints the summary. If any node dies, all others are stopped (the bridge
# first, so the motors get zero torque before anything else goes) and the
# script exits 1 naming the node. Ctrl-C stops everything the same way.
set -uo pipefail
set -m   # each node in its own process group: we forward signals by PID

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"

backend=mujoco
port=""
speed=""
duration=20
mode=lockstep
speed_step=""
yaw_rate=""
yaw_rate_step=""
course=""
record=""
log_dir=""
summary_json=""
layout=""      # one-process | separate | composed; default by --mode (below)
rt_priority=auto
incline=""
heading=""
climb=0
extra_bridge=()
namespace=""

usage() { awk 'NR > 1 && /^#/ { sub(/^# ?/, ""); print; next } NR > 1 { exit }' "${BASH_SOURCE[0]}"; }
die() { echo "run_stack.sh: $*" >&2; exit 2; }

while [ $# -gt 0 ]; do
    case "$1" in
        --backend) backend="${2:-}"; shift 2 ;;
        --port) port="${2:-}"; shift 2 ;;
        --speed) speed="${2:-}"; shift 2 ;;
        --duration) duration="${2:-}"; shift 2 ;;
        --mode) mode="${2:-}"; shift 2 ;;
        --speed-step) speed_step="${2:-}"; shift 2 ;;
        --yaw-rate) yaw_rate="${2:-}"; shift 2 ;;
        --yaw-rate-step) yaw_rate_step="${2:-}"; shift 2 ;;
        --course) course="${2:-}"; shift 2 ;;
        --record) record="${2:-}"; shift 2 ;;
        --log-dir) log_dir="${2:-}"; shift 2 ;;
        --summary-json) summary_json="${2:-}"; shift 2 ;;
        --seed) extra_bridge+=(-p "seed:=${2:-}"); shift 2 ;;
        --composed|--one-process|--separate)
            [ -z "$layout" ] || [ "$layout" = "${1#--}" ] || die "--$layout and $1 exclude each other"
            layout="${1#--}"; shift ;;
        --rt-priority) rt_priority="${2:-}"; shift 2 ;;
        --incline) incline="${2:-}"; shift 2 ;;
        --heading) heading="${2:-}"; shift 2 ;;
        --climb) climb=1; shift ;;
        --bridge-arg) extra_bridge+=(-p "${2:-}"); shift 2 ;;
        --namespace) namespace="${2:-}"; shift 2 ;;
        -h|--help) usage; exit 0 ;;
        *) die "unknown option '$1' (see --help)" ;;
    esac
done

case "$backend" in mujoco|serial) ;; *) die "--backend must be mujoco or serial, got '$backend'" ;; esac
if [ -n "$namespace" ]; then   # a ROS namespace: tokens of letters, digits and '_', not starting with a digit
    [[ "$namespace" =~ ^/?[A-Za-z_][A-Za-z0-9_]*(/[A-Za-z_][A-Za-z0-9_]*)*$ && "$namespace" != *__* ]] \
        || die "--namespace must be a ROS name (letters, digits, '_' and '/' between tokens, a token not starting with a digit, no '__'), got '$namespace'"
    namespace="/${namespace#/}"
fi
if [ -n "$record" ]; then   # before anything starts: a recording that cannot be written is one line
    record_dir="$(dirname -- "$record")"
    mkdir -p -- "$record_dir" 2>/dev/null && [ -w "$record_dir" ] && [ ! -d "$record" ] \
        || die "--record: cannot write the recording '$record' (is '$record_dir' a writable directory?)"
fi
case "$mode" in lockstep|realtime) ;; *) die "--mode must be lockstep or realtime, got '$mode'" ;; esac
if [ "$backend" = serial ]; then
    [ -n "$port" ] || die "--backend serial needs --port DEV (e.g. /dev/ttyUSB0)"
    [ "$mode" = realtime ] || { echo "run_stack.sh: the serial backend runs in real time; using --mode realtime" >&2; mode=realtime; }
fi
# The plan exchange in one process when the graph steps the sim; a process per node on the robot's clock.
[ -n "$layout" ] || { [ "$mode" = lockstep ] && layout=one-process || layout=separate; }
[[ "$duration" =~ ^[0-9]+([.][0-9]+)?$ ]] || die "--duration must be a positive number of seconds, got '$duration'"
if [ -n "$incline" ]; then
    [[ "$incline" =~ ^[-+]?[0-9]+([.][0-9]+)?$ ]] && awk -v x="$incline" 'BEGIN { exit !(x >= -90 && x <= 90) }' \
        || die "--incline must be a number of degrees in [-90, 90], got '$incline'"
fi
if [ -n "$heading" ]; then
    [ -n "$incline" ] || die "--heading needs --incline DEG (the running direction on that slope)"
    [[ "$heading" =~ ^[-+]?[0-9]+([.][0-9]+)?$ ]] && awk -v x="$heading" 'BEGIN { exit !(x >= -360 && x <= 360) }' \
        || die "--heading must be a number of degrees in [-360, 360], got '$heading'"
fi
if [ $climb -eq 1 ]; then
    [ -n "$incline" ] || die "--climb needs --incline DEG (the slope the climbing design climbs)"
    [ -z "$heading" ] || awk -v x="$heading" 'BEGIN { exit !(x == 0) }' \
        || die "--climb runs up the fall line only: drop --heading $heading"
    [ "$backend" = mujoco ] || die "--climb: the climbing design (30 mm crank) is a MuJoCo robot; the real robot has the 15 mm crank"
fi
case "$rt_priority" in
    auto) if [ "$mode" = lockstep ]; then rt_priority=off
          elif chrt -f 10 true 2>/dev/null; then rt_priority=10; else
              echo "run_stack.sh: no real-time scheduling for this user (chrt -f); nodes run at normal priority" >&2
              rt_priority=off; fi ;;
    off) ;;
    *) [[ "$rt_priority" =~ ^[0-9]+$ ]] && [ "$rt_priority" -ge 1 ] && [ "$rt_priority" -le 99 ] \
           || die "--rt-priority must be auto, off or an integer in [1, 99], got '$rt_priority'" ;;
esac

# DDS on loopback, on a domain of our own (override by exporting them first).
export ROS_AUTOMATIC_DISCOVERY_RANGE="${ROS_AUTOMATIC_DISCOVERY_RANGE:-LOCALHOST}"
export ROS_DOMAIN_ID="${ROS_DOMAIN_ID:-42}"
set +u
# shellcheck disable=SC1091
source "$ROOT/scripts/env.sh" || die "environment not ready: run scripts/setup.sh"
set -u

# Fast DDS leaves the shared-memory files of a killed process behind ("zombie" ports and
# segments in /dev/shm). A new participant that reuses such a port may never receive on it
# (eProsima/Fast-DDS#5053, #5469 on 2.14): one node deaf for a whole run. Fast DDS's own tool
# removes only the files whose owner is dead (their lock files are free), so live graphs of
# other users or domains are untouched.
if command -v fastdds >/dev/null 2>&1; then fastdds shm clean >/dev/null 2>&1 || true; fi

if [ -z "$log_dir" ]; then   # a directory of its own, also for two runs started in the same second
    mkdir -p "$ROOT/out"
    ns_tag="${namespace//\//_}"
    log_dir="$(mktemp -d "$ROOT/out/run_$(date +%Y%m%d_%H%M%S)${ns_tag}_XXXX")" || die "cannot make a log directory under out/"
fi
mkdir -p "$log_dir"
summary_json="${summary_json:-$log_dir/summary.json}"

share() { echo "$ROOT/ros2_ws/install/$1/share/$1/config/$2.yaml"; }
controller_params=()   # the four lls_control nodes' YAML files, for a process that composes them
for n in contact_detector leg_angle_planner gait_tuning crank_controller swing_controller; do
    controller_params+=(--params-file "$(share lls_control "$n")")
done

sim_time=true
[ "$backend" = serial ] && sim_time=false

common=(-p "use_sim_time:=$sim_time")
# Under a namespace every relative name moves with the nodes; /clock is absolute in ROS, so it is
# remapped too (the bridge's publisher and every node's time source).
[ -n "$namespace" ] && common+=(-r "__ns:=$namespace" -r "/clock:=$namespace/clock")
speed_args=()
[ -n "$speed" ] && speed_args=(-p "start_speed:=$speed")
planner_p=()           # the planner's NAME:=VALUE settings (as -p, or in the parameters file of a process of several nodes)
[ -n "$speed" ] && planner_p+=("speed:=$speed")
rad() { awk -v x="$1" 'BEGIN { printf "%.12g", x * atan2(0, -1) / 180 }'; }
odometry_args=()       # the leg_odometry node's -p settings (the climbing design's leg)
robot_state_args=()    # the robot_state node's -p settings (the climbing design's URDF)
traverse=0
if [ -n "$heading" ]; then   # the heading hold's steer on that slope (0 up or down the fall line, ~2 s)
    ros2 run lls_sim lls_analysis steer --incline "$incline" --heading "$heading" --speed "${speed:-1.0}" --json \
        > "$log_dir/steer.json" 2> "$log_dir/steer.log" || die "--heading $heading: $(tail -n 1 "$log_dir/steer.log")"
    steer_fields=$(python3 -c 'import json, sys
d = json.load(open(sys.argv[1])); print(int(d["across"]), repr(d["feedforward"]), repr(d["integral_gain"]))' \
        "$log_dir/steer.json") || die "--heading $heading: cannot read $log_dir/steer.json"
    read -r across feedforward integral <<< "$steer_fields"
    if [ "$across" = 1 ]; then
        traverse=1
        planner_p+=("heading.feedforward:=$feedforward" "heading.integral_gain:=$integral")
    fi
    [ "$backend" = mujoco ] && extra_bridge+=(-p "incline_heading:=$(rad "$heading")")
fi
if [ $climb -eq 1 ]; then   # the climbing design's feedback for that incline, identified on the robot (~4 s)
    ros2 run lls_sim lls_sim_run identify-climb --inclines "$incline" --out "$log_dir/climb_feedback.json" \
        > "$log_dir/identify_climb.log" 2>&1 || die "--climb: $(tail -n 1 "$log_dir/identify_climb.log")"
    planner_p+=("climb_feedback:=$log_dir/climb_feedback.json" "climb_incline:=$(rad "$incline")"
                "climbing_design:=true")
    odometry_args=(-p "climbing_design:=true")
    robot_state_args=(-p "climbing_design:=true")
    extra_bridge+=(-p "climb_start:=$log_dir/climb_feedback.json")
elif [ -n "$incline" ] && [ $traverse -eq 0 ]; then   # the gaits of that incline, from the rigid-body model (~1 s)
    ros2 run lls_sim lls_analysis table --incline "$incline" --heading "${heading:-0}" --csv "$log_dir/gait_table.csv" \
        > "$log_dir/gait_table.log" 2>&1 || die "--incline $incline: $(tail -n 1 "$log_dir/gait_table.log")"
    planner_p+=("gait_table:=$log_dir/gait_table.csv")
fi
[ -n "$incline" ] && [ "$backend" = mujoco ] && extra_bridge+=(-p "incline:=$(rad "$incline")")
# A course in lockstep: the path follower answers each /odom, and the planner plans each touch-down with the
# answer to the stance before it (lls_control.command_gate): the same course twice is the same run.
[ -n "$course" ] && [ "$mode" = lockstep ] && planner_p+=("cmd_vel.await_answer:=true")
planner_args=(--params-file "$(share lls_control gait_tuning)")   # the expert's profile, after its own file
for a in "${planner_p[@]}"; do planner_args+=(-p "$a"); done

declare -A pid_of=()     # node name -> pid
declare -A name_of=()    # pid -> node name
order=()                 # start order; stopped: the bridge first, then the rest at once

rt_nodes=" bridge contact_detector leg_angle_planner crank_controller swing_controller controllers graph "
rt_env() {  # rt_env NAME: the LLS_RT_PRIORITY setting of node NAME (node_main applies it)
    if [ "$rt_priority" != off ] && [[ "$rt_nodes" == *" $1 "* ]]; then echo "LLS_RT_PRIORITY=$rt_priority"
    else echo "LLS_RT_PRIORITY=off"; fi
}

start_node() {  # start_node NAME PKG EXE [ros-args...]
    local name="$1" pkg="$2" exe="$3"; shift 3
    env "$(rt_env "$name")" ros2 run "$pkg" "$exe" --ros-args --params-file "$(share "$pkg" "$name")" \
        -r "__node:=$name" "${common[@]}" "$@" > "$log_dir/$name.log" 2>&1 &
    local pid=$!
    pid_of[$name]=$pid
    name_of[$pid]=$name
    order+=("$name")
    echo "  started $name (pid $pid, log $log_dir/$name.log)"
}

stop_nodes() {  # stop_nodes NAME...: SIGINT to all of them at once, up to 3 s for them to exit, then TERM, KILL
    local pids=() n pid alive
    for n in "$@"; do
        pid="${pid_of[$n]:-}"
        [ -n "$pid" ] && kill -0 "$pid" 2>/dev/null && pids+=("$pid")
    done
    [ ${#pids[@]} -eq 0 ] && return
    kill -INT "${pids[@]}" 2>/dev/null
    for _ in $(seq 1 30); do
        alive=()
        for pid in "${pids[@]}"; do kill -0 "$pid" 2>/dev/null && alive+=("$pid"); done
        [ ${#alive[@]} -eq 0 ] && break
        sleep 0.1
    done
    for pid in "${pids[@]}"; do kill -0 "$pid" 2>/dev/null && kill -TERM "$pid" 2>/dev/null; done
    for pid in "${pids[@]}"; do kill -0 "$pid" 2>/dev/null && { sleep 0.5; break; }; done
    for pid in "${pids[@]}"; do kill -0 "$pid" 2>/dev/null && kill -KILL "$pid" 2>/dev/null; wait "$pid" 2>/dev/null; done
}

stopping=0
stop_all() {  # the bridge first (zero torque), then every other node at once (one at a time cost ~1.5 s a run)
    [ $stopping -eq 1 ] && return
    stopping=1
    local others=() n
    for n in "${order[@]}"; do [ "$n" = bridge ] || others+=("$n"); done
    stop_nodes bridge
    stop_nodes "${others[@]}"
}

interrupted=0
trap 'interrupted=1' INT TERM

echo "==> LLS stack: backend=$backend mode=$mode duration=${duration}s domain=$ROS_DOMAIN_ID${namespace:+ namespace=$namespace} layout=$layout rt-priority=$rt_priority${incline:+ incline=${incline}deg}${heading:+ heading=${heading}deg}$([ $climb -eq 1 ] && echo " climbing-design") logs=$log_dir"
bridge_args=(-p "backend:=$backend" -p "stepping:=$mode" "${speed_args[@]}" "${extra_bridge[@]}")
[ -n "$port" ] && bridge_args+=(-p "port:=$port")
# A process of several nodes takes each node's own settings from a parameters file: a -p NODE:NAME:=VALUE
# rule cannot name a node in a namespace, the file's /**/NODE keys match it in any.
node_settings_yaml() {  # node_settings_yaml NODE NAME:=VALUE...: a parameters-file block (nothing if none)
    local node="$1" a; shift
    [ $# -gt 0 ] || return 0
    printf '/**/%s:\n  ros__parameters:\n' "$node"
    for a in "$@"; do printf '    %s: %s\n' "${a%%:=*}" "${a#*:=}"; done
}
bridge_p=()
for a in "${bridge_args[@]}"; do [ "$a" = -p ] || bridge_p+=("$a"); done
if [ "$layout" = one-process ]; then
    # One process, one executor for the bridge and the four lls_control nodes (same names and topics).
    { node_settings_yaml bridge "${bridge_p[@]}"; node_settings_yaml leg_angle_planner "${planner_p[@]}"; } \
        > "$log_dir/graph_settings.yaml"
    cfg=(--params-file "$(share lls_sim bridge)" "${controller_params[@]}" --params-file "$log_dir/graph_settings.yaml")
    env "$(rt_env graph)" ros2 run lls_sim graph --ros-args "${cfg[@]}" "${common[@]}" \
        > "$log_dir/graph.log" 2>&1 &
    pid_of[graph]=$!; name_of[$!]=graph; order+=(graph)
    echo "  started graph: bridge + lls_control nodes (pid $!, log $log_dir/graph.log)"
else
    start_node bridge lls_sim bridge "${bridge_args[@]}"
fi
if [ "$layout" = one-process ]; then
    :   # started with the bridge above
elif [ "$layout" = composed ]; then
    # One process, one executor for the four lls_control nodes (same names and topics).
    node_settings_yaml leg_angle_planner "${planner_p[@]}" > "$log_dir/controllers_settings.yaml"
    cfg=("${controller_params[@]}")
    [ -s "$log_dir/controllers_settings.yaml" ] && cfg+=(--params-file "$log_dir/controllers_settings.yaml")
    env "$(rt_env controllers)" ros2 run lls_control controllers --ros-args "${cfg[@]}" "${common[@]}" \
        > "$log_dir/controllers.log" 2>&1 &
    pid_of[controllers]=$!; name_of[$!]=controllers; order+=(controllers)
    echo "  started controllers (pid $!, log $log_dir/controllers.log)"
else
    start_node contact_detector lls_control contact_detector
    start_node leg_angle_planner lls_control leg_angle_planner "${planner_args[@]}"
    start_node crank_controller lls_control crank_controller
    start_node swing_controller lls_control swing_controller
fi
# /odom from the leg encoders, switches and gyro (the planner runs its own copy for its speed loop).
start_node leg_odometry lls_control leg_odometry "${odometry_args[@]}"
# /robot_description (the URDF of the MJCF's robot) and the live /tf: odom -> base_link from /odom,
# the legs' frames from /joint_states while /tf has subscribers (RViz, Foxglove, the recorder).
start_node robot_state lls_sim robot_state "${robot_state_args[@]}"
if [ -n "$course" ]; then
    course_name=${course%%:*}
    course_size=2.0
    [ "$course_name" != "$course" ] && course_size=${course#*:}
    case "$course_name" in square|figure_eight) ;; *) die "--course $course: expected square or figure_eight[:SIZE]" ;; esac
    course_length=$(python3 -c 'import math, sys
n, s = sys.argv[1], float(sys.argv[2]); print(4 * s if n == "square" else 2 * math.pi * s)' "$course_name" "$course_size")         || die "--course $course: SIZE must be a number of metres"
    start_node path_follower lls_control path_follower -p "course:=$course_name" -p "size:=$course_size" ${speed:+-p "cruise_speed:=$speed"}
fi
if [ -n "$record" ]; then
    start_node recorder lls_sim recorder -p "output:=$(realpath -m "$record")"
fi
sup_args=(-p "duration:=$duration" -p "summary_json:=$summary_json" -p "steps_csv:=$log_dir/steps.csv")
[ -n "$speed" ] && sup_args+=(-p "cmd_speed:=$speed")
[ -n "$speed_step" ] && sup_args+=(-p "speed_step:=$speed_step")
[ -n "$yaw_rate" ] && sup_args+=(-p "cmd_yaw_rate:=$yaw_rate")
[ -n "$yaw_rate_step" ] && sup_args+=(-p "yaw_rate_step:=$yaw_rate_step")
[ -n "$course" ] && sup_args+=(-p "course_length:=$course_length" -p "publish_commands:=false")
[ -n "$record" ] && sup_args+=(-p "wait_for_recorder:=true")
start_node supervisor lls_sim supervisor "${sup_args[@]}"
# The supervisor's progress lines (every 5 s of robot time) on the console, one per line: tail ends once
# the supervisor has exited and its log is read to the end (a lockstep run can log its last lines just
# before it exits). Its stderr is dropped: when the pipeline is killed, the subshell may report "Terminated".
( tail -n +1 -F -s 0.1 --pid="${pid_of[supervisor]}" "$log_dir/supervisor.log" \
      | grep --line-buffered -o 'progress: .*' ) 2>/dev/null &
progress_pid=$!
disown "$progress_pid"

rc=0
while :; do
    if [ $interrupted -eq 1 ]; then
        echo "==> interrupted: stopping the graph (bridge first: zero torque)"
        rc=130
        break
    fi
    dead_pid=""
    wait -n -p dead_pid "${pid_of[@]}" 2>/dev/null
    status=$?
    [ $interrupted -eq 1 ] && continue
    [ -n "$dead_pid" ] || continue
    dead="${name_of[$dead_pid]:-unknown}"
    unset "pid_of[$dead]"
    if [ "$dead" = supervisor ] && [ $status -eq 0 ]; then
        echo "==> run complete"
        rc=0
    else
        echo "run_stack.sh: node '$dead' died (exit status $status); stopping the graph. Last lines of its log:" >&2
        tail -n 5 "$log_dir/$dead.log" | sed 's/^/    /' >&2
        rc=1
    fi
    break
done
stop_all
for _ in $(seq 1 20); do kill -0 "$progress_pid" 2>/dev/null || break; sleep 0.05; done   # its last lines
pkill -P "$progress_pid" 2>/dev/null; kill "$progress_pid" 2>/dev/null
wait "$progress_pid" 2>/dev/null    # reaped here, bash prints no "Terminated" for it
trap - INT TERM
if [ -f "$log_dir/supervisor.log" ] && [ $rc -eq 0 ]; then
    sed -n '/^==== summary/,$p' "$log_dir/supervisor.log"
fi
[ -n "$record" ] && [ -e "$record" ] && echo "recording: $record (plot: ros2 run lls_sim plot_recording $record)"
exit $rc
