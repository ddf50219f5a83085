#!/usr/bin/python3
"""Screenshot of rviz/uav_dqn.rviz during training, without a monitor (Xvfb).

    rosrun uav_dqn rviz_screenshot.py OUT.png [--seconds 90] [train.launch args ...]

Starts train.launch (rviz:=true, record:=false, a temporary run directory) on a ROS master of its
own and a virtual display, waits --seconds of wall time (the default reaches the training phase),
saves the screen as OUT.png and stops everything.
"""
import argparse
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from free_port import free_port  # noqa: E402
from xvfb import VirtualDisplay  # noqa: E402


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("out")
    ap.add_argument("--seconds", type=float, default=90.0)
    ap.add_argument("launch_args", nargs="*", help="more train.launch arguments, e.g. world:=compact_living_room")
    a = ap.parse_args()
    if not a.out.endswith(".png"):
        sys.exit("rviz_screenshot.py: OUT must end in .png")
    runs = tempfile.mkdtemp(prefix="uav_dqn_rviz_")
    port = free_port()
    with VirtualDisplay(1600, 900) as display:
        env = display.env()
        env["ROS_MASTER_URI"] = f"http://localhost:{port}"
        env.setdefault("ROS_IP", "127.0.0.1")
        log = open(os.path.join(runs, "launch.log"), "w")
        launch = subprocess.Popen(["roslaunch", "-p", str(port), "uav_dqn", "train.launch", "rviz:=true",
                                   "record:=false", f"runs_root:={runs}", "max_iterations:=0"] + a.launch_args,
                                  env=env, stdout=log, stderr=subprocess.STDOUT, start_new_session=True)
        try:
            deadline = time.time() + a.seconds
            while time.time() < deadline:
                if launch.poll() is not None:
                    sys.exit(f"rviz_screenshot.py: the launch ended early; see {log.name}")
                time.sleep(0.5)
            display.save_png(a.out)
            print(f"wrote {a.out} ({display.width}x{display.height})")
        finally:
            if launch.poll() is None:
                os.killpg(launch.pid, signal.SIGINT)
                try:
                    launch.wait(timeout=30)
                except subprocess.TimeoutExpired:
                    os.killpg(launch.pid, signal.SIGKILL)
            log.close()
    shutil.rmtree(runs, ignore_errors=True)


if __name__ == "__main__":
    main()
