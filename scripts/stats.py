"""The statistics behind every verdict of the reports (report.py, benchmark_report.py,
compare_flights.py): means with Student-t 95 % intervals, paired differences on the same starts,
intervals over two levels (seeds and starts), ratios with the reference's error counted, Holm's
correction, and verdicts read from intervals only. Distributions come from scipy.stats.

Flights are paired by their index: flight i of every policy starts at the sim's draw i of the same
seed, so the difference of two policies on flight i holds no start-to-start variation of the
starts' difficulty. One seed is judged across its flights (df = n - 1), a statement about that
policy only. An algorithm trained at several seeds is judged across seeds AND starts: its seeds
share the same 50 starts (a crossed design, seeds x starts), so the variance of its mean paired
difference is that of a two-way random-effects model without replication,
    Var(mean) = sigma_seed^2 / S + sigma_start^2 / n + sigma_resid^2 / (S n)
              = (MS_seed + MS_start - MS_resid) / (S n)     (expected mean squares),
with Satterthwaite's degrees of freedom; the interval is never taken narrower than the one-level
interval over the seeds' means (MS_seed / (S n), df S - 1), which the reports used before: with
three seeds that one often stays the wider.
"""
import math

from scipy import stats as _st

LEVEL = 0.95


def t_quantile(df):
    """The two-sided 95 % quantile of Student's t with df degrees of freedom (df may be fractional)."""
    return float(_st.t.ppf(0.5 + LEVEL / 2, df))


def _finite(values):
    return [x for x in values if x is not None and math.isfinite(x)]


def mean_ci(values):
    """(mean, half-width of the 95 % interval, n); the half-width is None below two values."""
    v = _finite(values)
    if not v:
        return None, None, 0
    m = sum(v) / len(v)
    if len(v) < 2:
        return m, None, 1
    sd = math.sqrt(sum((x - m) ** 2 for x in v) / (len(v) - 1))
    return m, t_quantile(len(v) - 1) * sd / math.sqrt(len(v)), len(v)


def paired(a, b):
    """b - a over the flights both flew ({flight index: distance} each): (mean, half-width, n)."""
    common = sorted(set(a) & set(b))
    return mean_ci([b[i] - a[i] for i in common if _finite([a[i], b[i]]) == [a[i], b[i]]])


def crossed_parts(rows):
    """The two candidate intervals of a seeds x starts table (rows: one list per seed, the same
    starts in the same order; two or more of each): (mean, (variance, df) over both levels,
    (variance, df) over the seeds' means alone)."""
    s, n = len(rows), len(rows[0])
    grand = sum(map(sum, rows)) / (s * n)
    seed_means = [sum(r) / n for r in rows]
    start_means = [sum(r[i] for r in rows) / s for i in range(n)]
    ss_seed = n * sum((m - grand) ** 2 for m in seed_means)
    ss_start = s * sum((m - grand) ** 2 for m in start_means)
    ss_resid = sum((rows[k][i] - seed_means[k] - start_means[i] + grand) ** 2 for k in range(s) for i in range(n))
    df_seed, df_start, df_resid = s - 1, n - 1, (s - 1) * (n - 1)
    ms_seed, ms_start, ms_resid = ss_seed / df_seed, ss_start / df_start, ss_resid / df_resid
    two_level = max(ms_seed + ms_start - ms_resid, 0.0)
    # Satterthwaite's df of MS_seed + MS_start - MS_resid.
    denominator = sum(m * m / d for m, d in ((ms_seed, df_seed), (ms_start, df_start), (ms_resid, df_resid)))
    df = max(two_level ** 2 / denominator, 1.0) if denominator > 0 else float(df_seed)
    return grand, (two_level / (s * n), df), (ms_seed / (s * n), float(df_seed))


def crossed(rows):
    """Mean of a seeds x starts table with the wider of its two candidate intervals (crossed_parts):
    over both levels, or over the seeds' means alone (never narrower than that, which the reports
    used before). (mean, variance, df)."""
    grand, both, seeds_only = crossed_parts(rows)
    width = lambda vd: t_quantile(vd[1]) * math.sqrt(vd[0])
    v, df = both if width(both) >= width(seeds_only) else seeds_only
    return grand, v, df


def _interval(mean, variance, df):
    return mean, (t_quantile(df) * math.sqrt(variance) if variance is not None else None)


def welch(a, b):
    """Mean of b - a over two independent samples with a 95 % Welch-Satterthwaite interval; None
    without two values each."""
    a, b = _finite(a), _finite(b)
    if len(a) < 2 or len(b) < 2:
        return None
    ma, mb = sum(a) / len(a), sum(b) / len(b)
    va = sum((x - ma) ** 2 for x in a) / (len(a) - 1) / len(a)
    vb = sum((x - mb) ** 2 for x in b) / (len(b) - 1) / len(b)
    df = (va + vb) ** 2 / (va ** 2 / (len(a) - 1) + vb ** 2 / (len(b) - 1)) if va + vb > 0 else len(a) + len(b) - 2
    return _interval(mb - ma, va + vb, df)


def _table(seeds, reference=None):
    """The starts every seed (and the reference) flew, and each seed's row over them: distances,
    or with a reference the paired differences."""
    keys = set.intersection(*(set(k for k, v in s.items() if v is not None and math.isfinite(v)) for s in seeds))
    if reference is not None:
        keys &= set(k for k, v in reference.items() if v is not None and math.isfinite(v))
    keys = sorted(keys)
    rows = [[s[k] - (reference[k] if reference is not None else 0.0) for k in keys] for s in seeds]
    return keys, rows


def mean_over_seeds(seeds):
    """A policy's mean flight over its seeds ({flight: distance} each, the same starts) with the
    two-level interval (crossed()): (mean, half-width, starts). One seed: over its flights."""
    keys, rows = _table(seeds)
    if len(rows) == 1:
        return mean_ci(rows[0])
    if len(keys) < 2:  # too few shared starts for two levels: over the seeds' means alone
        return mean_ci([sum(r) / len(r) for r in rows if r])
    m, v, df = crossed(rows)
    return (*_interval(m, v, df), len(keys))


def across_seeds(seeds_a, seeds_b):
    """Mean of (algorithm B) - (algorithm A), each a list of seeds ({flight: distance}) flown on the
    same starts: each algorithm's mean with its two-level variance (crossed()); the variances add
    (conservative: the part of the starts both share is not taken off). (mean, half-width, df)."""
    parts = []
    for seeds in (seeds_a, seeds_b):
        keys, rows = _table(seeds)
        if len(rows) >= 2 and len(keys) >= 2:
            parts.append(crossed(rows))
        elif len(rows) == 1 and len(keys) >= 2:
            m, h, n = mean_ci(rows[0])
            sd = h / t_quantile(n - 1)
            parts.append((m, sd * sd, float(n - 1)))
        else:
            return None
    (ma, va, da), (mb, vb, db) = parts
    v = va + vb
    df = v * v / (va * va / da + vb * vb / db) if v > 0 else min(da, db)
    m, h = _interval(mb - ma, v, df)
    return m, h, df


class Comparison:
    """A policy (one or more seeds, each {flight: distance}) against a reference on the same starts.

    by_seed: each seed's paired difference over its flights (mean, half-width, n). overall: with two
    or more seeds, over seeds and starts (crossed(): the seeds' spread and the starts' sampling),
    else the one seed's; `level` says which, `df` its degrees of freedom."""

    def __init__(self, seeds, reference):
        self.by_seed = [paired(reference, s) for s in seeds]
        self.flights = min((n for _, _, n in self.by_seed), default=0)
        ref = _finite(reference.values())
        self.reference_mean = sum(ref) / len(ref) if ref else None
        self.variance = None
        # The starts every seed and the reference flew, and each seed's paired differences on them
        # (the two-level interval and ratio() use the same table).
        self._keys, self._rows = _table(seeds, reference) if seeds else ([], [])
        self._reference = reference
        keys, rows = self._keys, self._rows
        if len(seeds) >= 2:
            self.level = "seeds and starts"
            if len(keys) >= 2:
                m, self.variance, self.df = crossed(rows)
                self.overall = (*_interval(m, self.variance, self.df), len(keys))
            else:
                self.overall, self.df = (None, None, 0), None
        elif seeds:
            self.overall, self.level = self.by_seed[0], "flights"
            m, h, n = self.overall
            self.df = n - 1 if n >= 2 else None
            if h is not None:
                self.variance = (h / t_quantile(self.df)) ** 2
        else:
            self.overall, self.level, self.df = (None, None, 0), "none", None

    def interval(self):
        m, h, _ = self.overall
        return (None, None) if m is None or h is None else (m - h, m + h)

    def p_value(self):
        """Two-sided p of 'no difference' under the same t as the interval; None without one."""
        m, _, _ = self.overall
        if m is None or self.variance is None or self.df is None:
            return None
        if self.variance == 0:
            return 0.0 if m != 0 else 1.0
        return float(2 * _st.t.sf(abs(m) / math.sqrt(self.variance), self.df))

    def ratio(self):
        """(ratio of means policy / reference, its interval): 1 + D / r with D the mean difference and
        r the reference's mean, both estimated from the same starts; the delta method counts the
        reference's error and its covariance with D (the same flights), with D's degrees of freedom."""
        m, _, _ = self.overall
        r = self.reference_mean
        if m is None or not r or self.variance is None or self.df is None:
            return (None if m is None or not r else 1 + m / r), (None, None)
        keys, rows = self._keys, self._rows
        ref = [self._reference[k] for k in keys]
        n = len(keys)
        r_mean = sum(ref) / n
        d_start = [sum(row[i] for row in rows) / len(rows) for i in range(n)]  # each start's mean difference
        d_mean = sum(d_start) / n
        var_r = sum((x - r_mean) ** 2 for x in ref) / (n - 1) / n
        cov = sum((d_start[i] - d_mean) * (ref[i] - r_mean) for i in range(n)) / (n - 1) / n
        var = self.variance / r_mean ** 2 + m * m * var_r / r_mean ** 4 - 2 * m * cov / r_mean ** 3
        h = t_quantile(self.df) * math.sqrt(max(var, 0.0))
        ratio = 1 + m / r_mean
        return ratio, (ratio - h, ratio + h)


def holm(p_values):
    """Holm's step-down adjusted p-values (same order; None stays None): the family-wise error of
    the verdicts of one report held at 5 %."""
    indexed = sorted((p, i) for i, p in enumerate(p_values) if p is not None)
    out = [None] * len(p_values)
    running = 0.0
    k = len(indexed)
    for rank, (p, i) in enumerate(indexed):
        running = max(running, min(1.0, (k - rank) * p))
        out[i] = running
    return out


def verdict(stat, flights, min_flights=50):
    """'beats', 'loses' or 'undecided ...' for a difference (mean, half-width, n) whose seeds flew
    `flights` paired flights each, from its interval only. Fewer than min_flights flights decide
    nothing (ten flights of one seed flew 0.66x and 1.75x the reactive rule on two draws)."""
    m, h, _ = stat
    if m is None:
        return "undecided (no flights)"
    if flights < min_flights:
        return f"undecided ({flights} paired flights per seed; a verdict needs {min_flights})"
    if h is None:
        return "undecided (no interval)"
    if m - h > 0:
        return "beats"
    if m + h < 0:
        return "loses (it flies less far)"
    return f"undecided (no difference shown: within {m - h:+.2f} .. {m + h:+.2f} m)"
