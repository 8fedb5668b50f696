"""A stand-in for the controllers in the serial fault tests (run as a process, needs rclpy).

    python tests/board_host_probe.py OUT_DIR

* answers every /joint_states sample on /crank_controller/joint_commands and
  /swing_controller/joint_commands (the bridge's default command sources)
  with a soft hold of the sampled position (kp 0.05 N m/rad), so the bridge
  can be armed and keeps the board fed;
* calls /bridge/arm whenever the file OUT_DIR/arm.request appears (and
  deletes it), appending the answer to OUT_DIR/arm.jsonl;
* appends every bridge status on /diagnostics, with the wall time it
  arrived (time.time()), to OUT_DIR/diagnostics.jsonl.
"""
import json
import sys
import time
from pathlib import Path

from diagnostic_msgs.msg import DiagnosticArray
from rclpy.node import Node
from sensor_msgs.msg import JointState
from std_srvs.srv import Trigger

from lls_control.impedance import JointImpedance
from lls_control.nodes.conversions import impedance_msg
from lls_control.nodes.node_main import run_node
from lls_control.nodes.qos import TICK_QOS
from lls_msgs_py.msg import ImpedanceCommand

SOURCES = {'crank_controller': ('left_crank', 'right_crank'), 'swing_controller': ('left_hip', 'right_hip')}


class Probe(Node):
    def __init__(self, out: Path):
        super().__init__('board_host_probe')
        self.out = out
        self.pubs = {s: self.create_publisher(ImpedanceCommand, f'/{s}/joint_commands', TICK_QOS)
                     for s in SOURCES}
        self.create_subscription(JointState, '/joint_states', self.on_joints, TICK_QOS)
        self.create_subscription(DiagnosticArray, '/diagnostics', self.on_diagnostics, 10)
        self.arm_client = self.create_client(Trigger, '/bridge/arm')
        self.create_timer(0.02, self.check_arm_request)

    def on_joints(self, msg: JointState) -> None:
        q = dict(zip(msg.name, msg.position))
        for source, joints in SOURCES.items():
            cmds = [JointImpedance(j, position=q.get(j, 0.0), kp=0.05) for j in joints]
            self.pubs[source].publish(impedance_msg(cmds, msg.header.stamp))

    def on_diagnostics(self, msg: DiagnosticArray) -> None:
        for st in msg.status:
            if st.name == 'lls_sim: bridge':
                row = {'wall': time.time(), **{kv.key: kv.value for kv in st.values}}
                with open(self.out / 'diagnostics.jsonl', 'a') as fh:
                    fh.write(json.dumps(row) + '\n')

    def check_arm_request(self) -> None:
        request = self.out / 'arm.request'
        if request.exists() and self.arm_client.service_is_ready():
            request.unlink()
            self.arm_client.call_async(Trigger.Request()).add_done_callback(self.on_arm_reply)

    def on_arm_reply(self, future) -> None:
        reply = future.result()
        with open(self.out / 'arm.jsonl', 'a') as fh:
            fh.write(json.dumps({'wall': time.time(), 'success': bool(reply and reply.success),
                                 'message': reply.message if reply else ''}) + '\n')


def main() -> int:
    out = Path(sys.argv[1])
    out.mkdir(parents=True, exist_ok=True)
    # The nodes' own spin loop (EventsExecutor, clean SIGINT / SIGTERM): rclpy.spin's
    # SingleThreadedExecutor cost this stand-in half a core at 1 kHz, on the cores the
    # emulator and the bridge under test need.
    return run_node(lambda: Probe(out), 'board_host_probe', args=sys.argv[:1])


if __name__ == '__main__':
    sys.exit(main())
