"""Why the world-state writer keeps 50 samples: a stalled monitor beside a match (docs/ros.md).

    python monitor_stall.py DOMAIN_ID

Launches a (c) match (players in one process, default teams), then two watchers of
/psp/world_state (test/nodes/nodes_harness.py's WorldWatcher, reliable, depth 1000);
stops one of them three times for 0.3 s (SIGSTOP, SIGCONT) and prints, for each, the
cycles it received, the gaps in them, and its longest pauses between two messages
(ms, cycle). A pause in the watcher that was never stopped means the referee waited.
Run from the repository root.
"""
import os
import signal
import subprocess
import sys
import time

dom = sys.argv[1]
env = dict(os.environ, ROS_DOMAIN_ID=dom, ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST")
child = r'''
import sys, time, os, json
sys.path.insert(0, os.path.join(os.getcwd(), "test", "nodes"))
from nodes_harness import WorldWatcher
w = WorldWatcher(int(os.environ["ROS_DOMAIN_ID"]))
orig = w._on_state
stamps = []
def on(data):
    orig(data); stamps.append(time.monotonic())
w._on_state = on
w.node.destroy_subscription(list(w.node.subscriptions)[0])
from psp_ros_msgs.msg import WorldState
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
w.node.create_subscription(WorldState, "/psp/world_state", on,
                           QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1000,
                                      reliability=ReliabilityPolicy.RELIABLE), raw=True)
time.sleep(float(sys.argv[1]))
c = w.cycles
u = [x for i, x in enumerate(c) if not (i and c[i-1] == x)]
gaps = [(a, b) for a, b in zip(u, u[1:]) if b != a + 1]
pauses = sorted(((stamps[i+1] - stamps[i]), c[i]) for i in range(len(stamps)-1))[-4:]
print(sys.argv[2], "received", len(u), "gaps", gaps[:5], len(gaps),
      "longest pauses", [(round(p*1000), cy) for p, cy in pauses])
w.close()
'''
launch = subprocess.Popen([sys.executable, "-m", "psp_ros.cli.main", "launch",
                           "--players-per-process", "11", "--max-cycles", "30000", "--quiet",
                           "--run-dir", f"/tmp/monitor_stall_{dom}"], env=env,
                          stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
time.sleep(12)
w = subprocess.Popen([sys.executable, "-c", child, "14", "stopped"], env=env)
w2 = subprocess.Popen([sys.executable, "-c", child, "14", "running"], env=env)
time.sleep(6)
for _ in range(3):
    os.kill(w.pid, signal.SIGSTOP)
    time.sleep(0.3)
    os.kill(w.pid, signal.SIGCONT)
    time.sleep(1.0)
w.wait()
w2.wait()
launch.send_signal(signal.SIGINT)
launch.wait(60)
