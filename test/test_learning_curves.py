#!/usr/bin/python3
"""learning_curves.py draws a training's curves from its topics while it runs: every episode of
every agent (found as it appears) in the CSV beside the figure, in iteration order, with the mean
over the last ~window episodes; the figure a whole PNG, redrawn as episodes come."""
import csv
import os
import shutil
import time
import unittest

import rospy
import rostest

from uav_dqn.msg import EpisodeStats, TrainStats

OUT = "/tmp/uav_dqn_learning_curves_test"


def rows(path):
    try:
        with open(path) as f:
            return list(csv.DictReader(f))
    except OSError:
        return []


class LearningCurves(unittest.TestCase):
    def test_episodes_of_every_agent_and_their_running_mean(self):
        shutil.rmtree(OUT, ignore_errors=True)
        pubs = {a: rospy.Publisher(f"/{a}/episode_stats", EpisodeStats, queue_size=50, latch=False)
                for a in ("uav0", "uav1")}
        stats = rospy.Publisher("/learner/train_stats", TrainStats, queue_size=10)
        deadline = time.time() + 20
        while any(p.get_num_connections() == 0 for p in pubs.values()) or stats.get_num_connections() == 0:
            self.assertLess(time.time(), deadline, "learning_curves did not subscribe to every agent")
            time.sleep(0.1)
        # Episodes of two agents, uav1's published first but at later iterations: returns 1..7.
        episodes = [("uav1", 5, 50, 5.0), ("uav1", 6, 60, 6.0), ("uav1", 7, 70, 7.0), ("uav0", 1, 10, 1.0),
                    ("uav0", 2, 20, 2.0), ("uav0", 3, 30, 3.0), ("uav0", 4, 40, 4.0)]
        for agent, n, it, r in episodes:
            pubs[agent].publish(EpisodeStats(agent=agent, episode=n, iteration=it, cumulative_reward=r,
                                             safe_flight_distance_m=2 * r, end_reason=EpisodeStats.END_CRASH))
        for k in range(3):
            stats.publish(TrainStats(env_steps=20 * k, updates=10 * k, loss=0.1, mean_q=1.0, greedy_probability=0.5))
        found = []
        deadline = time.time() + 20
        while len(found) < 7:
            self.assertLess(time.time(), deadline, f"the CSV holds {len(found)} of 7 episodes")
            time.sleep(0.2)
            found = rows(os.path.join(OUT, "curves.csv"))
        self.assertEqual([int(r["iteration"]) for r in found], [10, 20, 30, 40, 50, 60, 70])
        self.assertEqual([r["agent"] for r in found], ["uav0"] * 4 + ["uav1"] * 3)
        # The mean of the last 3: (1)/1, (1+2)/2, (1+2+3)/3, (2+3+4)/3, ... (5+6+7)/3.
        self.assertEqual([float(r["reward_mean3"]) for r in found], [1.0, 1.5, 2.0, 3.0, 4.0, 5.0, 6.0])
        self.assertEqual(float(found[-1]["distance_mean3_m"]), 12.0)
        self.assertEqual(found[0]["end_reason"], "crash")
        with open(os.path.join(OUT, "curves.png"), "rb") as f:
            png = f.read()
        self.assertTrue(png.startswith(b"\x89PNG\r\n\x1a\n"), png[:8])
        self.assertGreater(len(png), 10000)
        self.assertFalse(os.path.exists(os.path.join(OUT, "curves.png.tmp")))


if __name__ == "__main__":
    rospy.init_node("test_learning_curves")
    rostest.rosrun("uav_dqn", "learning_curves_check", LearningCurves)
