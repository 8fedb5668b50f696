"""A stand-in for the controllers in the serial fault tests (run as a process, needs rclpy).

    python tests/board_host_probe.py OUT_DIR

* sends the bridge's default plan sources' topics the initial plans of the
  gait at 1.0 m/s (the step-0 StancePlan and SwingPlan of each leg), every
  50 ms, as crank_controller and swing_controller re-send theirs: the bridge
  can be armed and hears its sources alive;
* subscribes to /foot_contact, as the contact detector does;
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
from std_srvs.srv import Trigger

from lls_control.gait_controller import GaitController
from lls_control.gait_planner import GaitPlanner
from lls_control.gait_table import GaitTable
from lls_control.nodes.conversions import plan_to_msg, stamp_of
from lls_control.nodes.node_main import run_node
from lls_control.nodes.qos import EVENT_QOS, PLAN_QOS
from lls_msgs_py.msg import FootContact, StancePlan, SwingPlan


class Probe(Node):
    def __init__(self, out: Path):
        super().__init__('board_host_probe')
        self.out = out
        plans = GaitController(GaitPlanner(GaitTable.default().lookup(1.0))).initial_plans()
        self.stance = [plan_to_msg(st, stamp_of(0.0)) for st, _ in plans.values()]
        self.swing = [plan_to_msg(sw, stamp_of(0.0)) for _, sw in plans.values()]
        self.pub_stance = self.create_publisher(StancePlan, '/crank_controller/stance_plan', PLAN_QOS)
        self.pub_swing = self.create_publisher(SwingPlan, '/swing_controller/swing_plan', PLAN_QOS)
        self.create_subscription(DiagnosticArray, '/diagnostics', self.on_diagnostics, 10)
        # It stands in for the contact detector too: the bridge arms only once /foot_contact is heard.
        self.create_subscription(FootContact, '/foot_contact', lambda _msg: None, EVENT_QOS)
        self.arm_client = self.create_client(Trigger, '/bridge/arm')
        self.create_timer(0.05, self.send_plans)
        self.create_timer(0.02, self.check_arm_request)

    def send_plans(self) -> None:
        for msg in self.stance:
            self.pub_stance.publish(msg)
        for msg in self.swing:
            self.pub_swing.publish(msg)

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
    return run_node(lambda: Probe(out), 'board_host_probe', args=sys.argv[:1])


if __name__ == '__main__':
    sys.exit(main())
