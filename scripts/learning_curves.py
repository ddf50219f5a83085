#!/usr/bin/python3
"""learning_curves: a training's curves while it runs, from its topics (train.launch starts it).

Subscribes /learner/train_stats and every agent's episode_stats (/uavN/episode_stats, found as they
appear) and every ~period_s (20) redraws four panels into ~png: the return of each episode with
its mean over the last ~window (20) episodes, the safe flight distance likewise (both over the
run's iteration), the learner's loss and mean Q, and the greedy probability with the updates and
steps per second (over the env steps). Beside it, ~csv holds the episode series as plotted. Both
are replaced whole (a viewer never reads half a file), so an image viewer that reloads, or a
browser, shows a headless training live. ~png defaults to RUN_DIR/learning_curves.png, RUN_DIR
being the one the learner names (its ~active_run_dir; nothing is drawn before it has), ~csv to the
same name with .csv. After the training the whole run's figures come from its bags:
`rosrun uav_dqn bag_eval RUN_DIR`.
"""
import collections
import csv
import os
import threading

import matplotlib

matplotlib.use("Agg")  # files only: also on a machine without a display
import matplotlib.pyplot as plt  # noqa: E402
import rospy  # noqa: E402

from uav_dqn.msg import EpisodeStats, TrainStats  # noqa: E402

END_NAMES = {0: "crash", 1: "collision", 2: "timeout", 3: "distance cap", 4: "aborted"}


def running_mean(values, window):
    """The mean of each value with the up to window - 1 values before it."""
    out, total, q = [], 0.0, collections.deque()
    for v in values:
        q.append(v)
        total += v
        if len(q) > window:
            total -= q.popleft()
        out.append(total / len(q))
    return out


def replace_file(path, write):
    """Writes PATH through PATH.tmp and a rename: a reader sees the old file or the new one."""
    tmp = path + ".tmp"
    write(tmp)
    os.replace(tmp, path)


class Curves:
    def __init__(self):
        self.window = rospy.get_param("~window", 20)
        self.period = rospy.get_param("~period_s", 20.0)
        if not isinstance(self.window, int) or self.window < 1:
            raise ValueError(f"parameter {rospy.resolve_name('~window')} must be an integer >= 1, not {self.window!r}")
        if not isinstance(self.period, (int, float)) or not self.period > 0:
            raise ValueError(f"parameter {rospy.resolve_name('~period_s')} must be a number > 0, not {self.period!r}")
        self.png = rospy.get_param("~png", "")
        self.csv = rospy.get_param("~csv", "")
        self.run_dir = ""  # the learner's, once it has named it
        self.lock = threading.Lock()
        self.episodes = []  # (iteration, agent, episode, return, distance, end)
        self.stats = []     # (env_steps, updates, loss, mean_q, greedy, updates_per_s, env_steps_per_s)
        self.subscribed = set()
        self.changed = False
        rospy.Subscriber("/learner/train_stats", TrainStats, self.on_stats, queue_size=50)
        self.find_agents()
        rospy.Timer(rospy.Duration(2.0), lambda _: self.find_agents())
        rospy.Timer(rospy.Duration(self.period), lambda _: self.draw())

    def find_agents(self):
        """Subscribes every agent's episode_stats as it appears; learns the learner's run directory."""
        if not self.png and not self.run_dir:
            self.run_dir = rospy.get_param("/learner/active_run_dir", "").split("|", 1)[-1]
        for topic, kind in rospy.get_published_topics():
            if kind == "uav_dqn/EpisodeStats" and topic.endswith("/episode_stats") and topic not in self.subscribed:
                self.subscribed.add(topic)
                rospy.Subscriber(topic, EpisodeStats, self.on_episode, queue_size=100)
                rospy.loginfo("learning_curves: reading %s", topic)

    def on_episode(self, m):
        with self.lock:
            self.episodes.append((m.iteration, m.agent, m.episode, m.cumulative_reward, m.safe_flight_distance_m,
                                  m.end_reason))
            self.changed = True

    def on_stats(self, m):
        with self.lock:
            self.stats.append((m.env_steps, m.updates, m.loss, m.mean_q, m.greedy_probability, m.updates_per_s,
                               m.env_steps_per_s))
            self.changed = True

    def paths(self):
        """Where the figure and the CSV go; None while the learner has not named its run directory."""
        png = self.png or (os.path.join(self.run_dir, "learning_curves.png") if self.run_dir else None)
        return (png, self.csv or os.path.splitext(png)[0] + ".csv") if png else None

    def draw(self):
        with self.lock:
            if not self.changed:
                return
            episodes = sorted(self.episodes)  # by iteration: agents side by side interleave
            stats = list(self.stats)
            paths = self.paths()
            if paths is None:
                return
            self.changed = False
        png, csv_path = paths
        os.makedirs(os.path.dirname(os.path.abspath(png)), exist_ok=True)
        it = [e[0] for e in episodes]
        ret_mean = running_mean([e[3] for e in episodes], self.window)
        dist_mean = running_mean([e[4] for e in episodes], self.window)

        def write_csv(path):
            with open(path, "w", newline="") as f:
                w = csv.writer(f)
                w.writerow(["iteration", "agent", "episode", "cumulative_reward", "safe_flight_distance_m", "end_reason",
                            f"reward_mean{self.window}", f"distance_mean{self.window}_m"])
                for e, r, d in zip(episodes, ret_mean, dist_mean):
                    w.writerow([e[0], e[1], e[2], f"{e[3]:.6g}", f"{e[4]:.6g}", END_NAMES.get(e[5], e[5]), f"{r:.6g}",
                                f"{d:.6g}"])

        fig, ax = plt.subplots(2, 2, figsize=(12, 7), constrained_layout=True)
        for a, k, mean, label in ((ax[0][0], 3, ret_mean, "return"), (ax[0][1], 4, dist_mean, "safe flight distance (m)")):
            a.plot(it, [e[k] for e in episodes], ".", alpha=0.3, markersize=3, label="episode")
            a.plot(it, mean, "-", label=f"mean of the last {self.window}")
            a.set_xlabel("iteration")
            a.set_ylabel(label)
            a.legend(loc="upper left")
        steps = [s[0] for s in stats]
        ax[1][0].plot(steps, [s[2] for s in stats], "-", label="loss")
        ax[1][0].set_xlabel("env steps")
        ax[1][0].set_ylabel("loss")
        q = ax[1][0].twinx()
        q.plot(steps, [s[3] for s in stats], "-", color="tab:orange", label="mean Q")
        q.set_ylabel("mean Q", color="tab:orange")
        ax[1][1].plot(steps, [s[4] for s in stats], "-", label="greedy probability")
        ax[1][1].set_ylim(0, 1)
        ax[1][1].set_xlabel("env steps")
        ax[1][1].set_ylabel("greedy probability")
        rate = ax[1][1].twinx()
        rate.plot(steps, [s[5] for s in stats], "-", color="tab:green", label="updates/s")
        rate.plot(steps, [s[6] for s in stats], "-", color="tab:red", label="steps/s")
        rate.set_ylabel("per wall second")
        rate.legend(loc="lower right")
        last = f", {stats[-1][1]} updates" if stats else ""
        fig.suptitle(f"{len(episodes)} episodes, iteration {it[-1] if it else 0}{last}")
        replace_file(png, lambda path: fig.savefig(path, format="png", dpi=80))
        plt.close(fig)
        replace_file(csv_path, write_csv)  # last: a CSV with every episode means a figure of them


def main():
    rospy.init_node("learning_curves")
    try:
        curves = Curves()
    except ValueError as e:
        rospy.logfatal("learning_curves: %s", e)
        raise SystemExit(1)
    rospy.on_shutdown(curves.draw)  # the last episodes too
    rospy.spin()


if __name__ == "__main__":
    main()
