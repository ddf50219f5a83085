#!/usr/bin/python3
"""Validation flights in the closed loop (closed_loop.launch): the continuous sim and policy_node,
flight i from the sim's draw i (the starts of evaluate.launch with the same seed and jitter).

For each flight: reset to draw i, enable policy_node, wait until the reward node's crash flag or a
collision (the flight's end: as the actor ends a lock-step flight), or until the drone is within
the cap (min(distance_cap_m, the start's reach): a success), or until max_flight_s of sim time (a
timeout); then disable. Writes RUN_DIR/flights.csv with evaluate.launch's columns, so that
scripts/stats.py pairs the two loops flight by flight, and prints one line per flight.

Parameters (private): flights, distance_cap_m, max_flight_s, run_dir.
"""
import csv
import os
import sys

import rospy
from std_msgs.msg import Bool
from uav_dqn.msg import StepInfo, StepReward
from uav_dqn.srv import ResetEpisode, ResetEpisodeRequest


class Flights:
    """The current flight's end, taken at the frame that ends it (not when the loop below next looks:
    the sim may have flown on), from the sim's step_info and the reward node's crash flag."""

    def __init__(self):
        self.start(0, 0.0)
        rospy.Subscriber("/uav0/step_info", StepInfo, self.on_info, queue_size=100)
        rospy.Subscriber("/uav0/reward", StepReward, self.on_reward, queue_size=100)

    def start(self, episode, goal):
        self.episode, self.goal = episode, goal
        self.distance = {}  # frame -> distance flown (m)
        self.last = (0, 0.0)  # the newest frame and its distance
        self.end = None  # (reason, frame, distance)

    def finish(self, reason, frame, distance):
        if self.end is None:
            self.end = (reason, frame, distance)

    def on_info(self, m):
        if m.episode != self.episode:
            return
        self.distance[m.step] = m.distance_m
        self.last = (m.step, m.distance_m)
        if m.collision:
            self.finish("collision", m.step, m.distance_m)
        elif m.distance_m >= self.goal:
            self.finish("distance cap", m.step, m.distance_m)

    def on_reward(self, m):
        if m.episode == self.episode and m.step > 0 and m.crash:
            self.finish("crash", m.step, self.distance.get(m.step, self.last[1]))


def main():
    rospy.init_node("closed_loop_flights")
    n = int(rospy.get_param("~flights", 5))
    cap = float(rospy.get_param("~distance_cap_m", 100.0))
    max_s = float(rospy.get_param("~max_flight_s", 300.0))
    out = rospy.get_param("~run_dir", "")
    if n < 1 or cap <= 0 or max_s <= 0 or not out:
        rospy.logfatal("closed_loop_flights: flights >= 1, distance_cap_m > 0, max_flight_s > 0 and run_dir are needed")
        sys.exit(1)
    os.makedirs(out, exist_ok=True)
    f = Flights()
    rospy.wait_for_service("/uav0/reset", 60)
    reset = rospy.ServiceProxy("/uav0/reset", ResetEpisode)
    # policy_node's ~enable topic (Debian packages no Python std_srvs for its set_enabled service).
    enabler = rospy.Publisher("/policy_node/enable", Bool, queue_size=10, latch=True)
    deadline = rospy.Time.now() + rospy.Duration(60)
    while enabler.get_num_connections() == 0 and not rospy.is_shutdown() and rospy.Time.now() < deadline:
        rospy.sleep(0.1)
    if enabler.get_num_connections() == 0:
        rospy.logfatal("closed_loop_flights: policy_node does not listen on /policy_node/enable")
        sys.exit(1)

    def enable(on):
        enabler.publish(Bool(data=on))
    rows = []
    for i in range(n):
        enable(False)
        r = reset(ResetEpisodeRequest(start_index=ResetEpisodeRequest.DRAWN_START, draw=i))
        if not r.success:
            rospy.logfatal("closed_loop_flights: reset to draw %d failed: %s", i, r.message)
            sys.exit(1)
        f.start(r.episode, min(cap, r.reach_m) if r.reach_m > 0 else cap)
        t0 = rospy.Time.now()
        enable(True)
        rate = rospy.Rate(50)
        while not rospy.is_shutdown() and f.end is None:
            if (rospy.Time.now() - t0).to_sec() > max_s:
                f.finish("timeout", *f.last)
                break
            rate.sleep()
        enable(False)
        if f.end is None:  # shut down mid-flight: nothing to write
            sys.exit(1)
        end, steps, d = f.end
        # No processing time per metre here (the loop runs on sim time) and no reward sum: NaN, 0.
        rows.append([i, "uav0", r.episode, steps, f"{d:.4f}", "nan", "0", end, r.world, f"{r.reach_m:.4f}"])
        rospy.loginfo("closed_loop_flights: flight %d/%d: %.2f m, ended by %s", i + 1, n, d, end)
    path = os.path.join(out, "flights.csv")
    with open(path + ".tmp", "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["flight", "agent", "episode", "steps", "safe_flight_distance_m", "time_per_metre_s",
                    "cumulative_reward", "end_reason", "world", "reach_m"])
        w.writerows(rows)
    os.replace(path + ".tmp", path)
    dist = [float(x[4]) for x in rows]
    ok = sum(x[7] == "distance cap" for x in rows)
    rospy.loginfo("closed_loop_flights: %d flights, mean %.2f m, %d/%d successes; wrote %s", n, sum(dist) / n, ok, n, path)
    rospy.signal_shutdown("done")


if __name__ == "__main__":
    main()
