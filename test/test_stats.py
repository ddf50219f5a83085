#!/usr/bin/python3
"""scripts/stats.py against values computed by hand (the formulas worked through on paper, or
textbook tables), and the verdict's edges. Run: /usr/bin/python3 test/test_stats.py (test_evaluation
runs it)."""
import math
import os
import sys
import unittest

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "scripts"))
import stats  # noqa: E402


class Quantiles(unittest.TestCase):
    def test_student_t_beyond_thirty_degrees_of_freedom(self):
        # Tables: t(0.975; 49) = 2.0096, t(0.975; 199) = 1.9720, t(0.975; 4) = 2.7764.
        self.assertAlmostEqual(stats.t_quantile(49), 2.0096, places=4)
        self.assertAlmostEqual(stats.t_quantile(199), 1.9720, places=4)
        self.assertAlmostEqual(stats.t_quantile(4), 2.7764, places=4)

    def test_mean_interval(self):
        m, h, n = stats.mean_ci([1, 2, 3, 4, 5])
        self.assertEqual((m, n), (3, 5))
        self.assertAlmostEqual(h, 2.7764 * math.sqrt(2.5) / math.sqrt(5), places=3)  # 1.9632
        self.assertEqual(stats.mean_ci([7.0]), (7.0, None, 1))
        self.assertEqual(stats.mean_ci([None, float("nan")]), (None, None, 0))


class TwoLevels(unittest.TestCase):
    # Seeds x starts [[1, 2, 3], [2, 3, 7]] by hand: grand mean 3; MS_seed 6, MS_start 6.5,
    # MS_resid 1.5; Var = (6 + 6.5 - 1.5) / 6 = 1.8333; Satterthwaite df = 11^2 / (6^2/1 +
    # 6.5^2/2 + 1.5^2/2) = 121 / 58.25 = 2.0773.
    def test_crossed_variance_and_degrees_of_freedom(self):
        m, (v, df), (v_seeds, df_seeds) = stats.crossed_parts([[1, 2, 3], [2, 3, 7]])
        self.assertAlmostEqual(m, 3.0)
        self.assertAlmostEqual(v, 11 / 6)
        self.assertAlmostEqual(df, 121 / 58.25)
        self.assertAlmostEqual(v_seeds, 6 / 6)  # MS_seed / (S n)
        self.assertEqual(df_seeds, 1.0)
        # The wider: t(1) sqrt(1) = 12.71 against t(2.08) sqrt(1.83) = 5.6.
        self.assertEqual(stats.crossed([[1, 2, 3], [2, 3, 7]])[1:], (1.0, 1.0))

    def test_never_narrower_than_the_seeds_means_alone(self):
        # Identical starts (no start-to-start spread): the seeds' means alone.
        m, v, df = stats.crossed([[1, 1, 1], [3, 3, 3], [5, 5, 5]])
        seed_means = stats.mean_ci([1, 3, 5])
        self.assertAlmostEqual(m, 3.0)
        self.assertEqual(df, 2.0)
        self.assertAlmostEqual(stats.t_quantile(df) * math.sqrt(v), seed_means[1])

    def test_a_comparison_across_seeds_counts_the_starts(self):
        reference = {i: 10.0 + (i % 5) for i in range(50)}
        # Three seeds, each 2 m ahead on average, with a start effect shared by all three seeds.
        shared = {i: (3.0 if i % 2 else -3.0) for i in range(50)}
        seeds = [{i: reference[i] + 2.0 + shared[i] + 0.1 * k for i in range(50)} for k in range(3)]
        c = stats.Comparison(seeds, reference)
        self.assertEqual(c.level, "seeds and starts")
        m, h, n = c.overall
        self.assertAlmostEqual(m, 2.1)
        self.assertEqual(n, 50)
        one_level = stats.mean_ci([s[0] for s in c.by_seed])
        self.assertGreater(h, 3 * one_level[1], "the starts' sampling widens the interval (0.87 against 0.25)")
        # By hand: the start effect (+-3) gives MS_start = 3 * 9 * 50 / 49, MS_seed = 50 * 0.01,
        # MS_resid = 0: Var = (0.5 + 27.551) / 150.
        self.assertAlmostEqual(c.variance, (0.5 + 3 * 9 * 50 / 49) / 150, places=6)

    def test_welch_with_satterthwaite(self):
        # a: mean 2, var 1 (n 3); b: mean 5, var 4 (n 3): se^2 = 1/3 + 4/3; df = (5/3)^2 / ((1/9 + 16/9) / 2) = 2.941.
        m, h = stats.welch([1, 2, 3], [3, 5, 7])
        self.assertAlmostEqual(m, 3.0)
        df = (5 / 3) ** 2 / ((1 / 9 + 16 / 9) / 2)
        self.assertAlmostEqual(h, stats.t_quantile(df) * math.sqrt(5 / 3))


class Ratio(unittest.TestCase):
    def test_the_reference_mean_is_not_exact(self):
        # Reference [10, 12, 8, 10], policy [20, 25, 15, 20]: D = [10, 13, 7, 10], mean 10, Var(D-bar)
        # 1.5; r-bar 10, Var(r-bar) 2/3; Cov(D-bar, r-bar) 1: Var(ratio) = 1.5/100 + 100 (2/3)/1e4
        # - 2 * 10 * 1 / 1e3 = 0.0016667, t(3) = 3.1824: half-width 0.1299.
        c = stats.Comparison([{0: 20, 1: 25, 2: 15, 3: 20}], {0: 10, 1: 12, 2: 8, 3: 10})
        ratio, (lo, hi) = c.ratio()
        self.assertAlmostEqual(ratio, 2.0)
        self.assertAlmostEqual((hi - lo) / 2, 3.1824 * math.sqrt(0.0016667), places=3)


class Multiplicity(unittest.TestCase):
    def test_holm(self):
        adjusted = stats.holm([0.01, 0.04, 0.03, 0.5, None])
        expected = [0.04, 0.09, 0.09, 0.5, None]
        for a, e in zip(adjusted, expected):
            if e is None:
                self.assertIsNone(a)
            else:
                self.assertAlmostEqual(a, e)

    def test_p_value_matches_the_interval(self):
        c = stats.Comparison([{i: 1.0 + (i % 7) * 0.5 for i in range(50)}], {i: 0.0 for i in range(50)})
        lo, hi = c.interval()
        self.assertGreater(lo, 0)
        self.assertLess(c.p_value(), 0.05)


class Verdicts(unittest.TestCase):
    def test_an_interval_holding_zero_decides_nothing(self):
        self.assertTrue(stats.verdict((1.0, 1.5, 50), 50).startswith("undecided"))
        self.assertTrue(stats.verdict((-1.0, 1.5, 50), 50).startswith("undecided"))
        self.assertEqual(stats.verdict((1.0, 0.5, 50), 50), "beats")
        self.assertTrue(stats.verdict((-1.0, 0.5, 50), 50).startswith("loses"))
        self.assertTrue(stats.verdict((5.0, 0.5, 10), 10).startswith("undecided (10 paired flights"))

    def test_the_corridor_verdict_of_the_issue_is_undecided_with_the_right_quantile(self):
        # -8.99 +- 8.87 with 1.96 is 4.52 s.e.; with t(0.975; 49) = 2.0096 it is -8.99 +- 9.09.
        se = 8.87 / 1.96
        self.assertTrue(stats.verdict((-8.99, stats.t_quantile(49) * se, 50), 50).startswith("undecided"))


if __name__ == "__main__":
    unittest.main(verbosity=2)
