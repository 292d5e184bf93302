"""Coverage check of the risk estimator (issue 14 item 3): does the 95 % upper bound on a bad
event's rate cover the true rate in about 95 % of repetitions?

For each synthetic case of :mod:`fwland.metrics.coverage` (margins with a rate known in closed
form: normal margins from 1e-2 down to 1e-5, a heavy Student-t(4) tail, a rare fault mode,
two importance-sampled cases), it draws ``--runs`` runs ``--repetitions`` times (seeded),
estimates the rate with :func:`fwland.metrics.risk.event_rate` and prints, one line per case:
the repetitions, the nominal and observed coverage of the upper bound (with the binomial
standard error of the observed share), the median and 90th-percentile bound / truth, the share
of repetitions decided by the tail fit and the share with zero events.

It then prints the variants the estimator does not use, measured the same way, so the choice
can be checked: the bootstrap bound of the tail (``bound="bootstrap"``) and, for the
importance-sampled cases, Kish's effective sample size (``weighted_method="kish"``).

With matplotlib installed (``pip install -e ".[plot]"``), ``--figure PATH`` writes the coverage
per case with its binomial 95 % band around the nominal, and the bound / truth ratios.

Usage: ``python scripts/check_risk_coverage.py [--repetitions 1000] [--runs 1000] [--seed 0]
[--figure reports/risk_coverage.png] [--no-variants]``
"""

from __future__ import annotations

import argparse
import math
import time
from pathlib import Path

from fwland.metrics.coverage import CoverageResult, cases, check_coverage


def line(r: CoverageResult, label: str = "") -> str:
    se = math.sqrt(r.observed * (1 - r.observed) / r.repetitions)
    return (
        f"{r.case:58s} {label:10s} reps {r.repetitions:5d}  nominal {r.nominal:.2f}  "
        f"observed {r.observed:.3f} +- {se:.3f}  bound/truth median "
        f"{r.median_bound_over_truth:8.2f} p90 {r.p90_bound_over_truth:8.2f}  "
        f"tail {r.tail_share:.2f}  zero events "
        f"{r.zero_count_share:.2f}"
    )


def figure(results: list[CoverageResult], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (a, b) = plt.subplots(2, 1, figsize=(9, 7), sharex=True)
    x = range(len(results))
    n = results[0].repetitions
    band = 1.96 * math.sqrt(0.95 * 0.05 / n)
    a.axhspan(0.95 - band, 0.95 + band, color="0.85", label=f"95 % +- binomial band ({n} reps)")
    a.axhline(0.95, color="0.4", lw=1)
    a.plot(x, [r.observed for r in results], "o", color="C0", label="observed coverage")
    a.set_ylim(0.8, 1.01)
    a.set_ylabel("coverage of the 95 % bound")
    a.legend(loc="lower left", fontsize=8)
    b.semilogy(x, [r.median_bound_over_truth for r in results], "s", label="median")
    b.semilogy(x, [r.p90_bound_over_truth for r in results], "^", label="90th percentile")
    b.set_ylabel("upper bound / true rate")
    b.legend(fontsize=8)
    b.set_xticks(
        list(x),
        [r.case.replace(", rate", "\nrate") for r in results],
        rotation=30,
        ha="right",
        fontsize=7,
    )
    fig.suptitle(f"Risk estimator coverage, {results[0].runs_n} runs per repetition")
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=120)
    print(f"figure: {path}")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--repetitions", type=int, default=1000)
    ap.add_argument("--runs", type=int, default=1000)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--figure", type=Path, default=None)
    ap.add_argument("--no-variants", action="store_true")
    args = ap.parse_args()
    t0 = time.perf_counter()
    print(
        f"estimator: fwland.metrics.risk.event_rate (profile tail bound, weighted effective "
        f"counts); {args.runs} runs per repetition, seed {args.seed}"
    )
    results = []
    for case in cases(args.runs):
        r = check_coverage(case, args.repetitions, seed=args.seed)
        results.append(r)
        print(line(r, "estimator"), flush=True)
    if not args.no_variants:
        print("variants (not used by the estimator):")
        for case in cases(args.runs):
            if case.importance:
                r = check_coverage(case, args.repetitions, seed=args.seed, weighted_method="kish")
                print(line(r, "kish"), flush=True)
            elif case.truth * case.runs_n < 5:
                r = check_coverage(case, args.repetitions, seed=args.seed, bound="bootstrap")
                print(line(r, "bootstrap"), flush=True)
    print(f"seconds: {time.perf_counter() - t0:.1f}")
    if args.figure is not None:
        try:
            figure(results, args.figure)
        except ImportError:
            print("figure: skipped (matplotlib not installed; pip install -e '.[plot]')")


if __name__ == "__main__":
    main()
