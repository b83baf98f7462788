"""PBU with other rules for what its "not mapped" state scores (docs/baselines.md, "A new place on the
row's own scale" and "on the map's own scale"): the fixed similarity s_new, the keyframe's row — mean +
z sd, or median + z robust sd (1.4826 · MAD) — or the map (`map:Q`: quantile Q of each map keyframe's
best similarity to map nodes more than w_u keyframes away), run on one split beside each other through
the Python API; prints Table II, then per variant the tuning measure of docs/baselines.md (the best BLA
over τ on every case, validation and test together) and the best test P.O. accuracy over τ.

    python scripts/pbu-new-state.py SPLIT fixed:0.25,mean:2,med:1.5,map:0 [JOBS]
"""

import argparse
import sys
from dataclasses import dataclass, replace

import numpy as np

import topobench_sim as tb
from topobench_sim.errors import InputError
from topobench_sim.mappers.learned import BeliefUpdate
from topobench_sim.records import CASE_TYPES
from topobench_sim.scoring.rates import bla


RULES = ("fixed", "mean", "med", "map")


@dataclass(frozen=True)
class NewStatePBU(BeliefUpdate):
    """The shipped PBU whose new state scores by `rule` ("fixed", "mean", "med", "map") with value `z`."""

    rule: str = "fixed"
    z: float = 0.22
    name: str = "pbu-variant"

    def run(self, view, taus):  # noqa: D102
        if self.rule != "map":
            return super().run(view, taus)
        return replace(self, rule="fixed", z=map_new_score(view, self.w_u, self.z)).run(view, taus)

    def _likelihood(self, q: np.ndarray) -> np.ndarray:
        if self.rule == "fixed":
            s_new = self.z
        elif self.rule == "med":
            med = np.median(q)
            s_new = float(med + self.z * 1.4826 * np.median(np.abs(q - med)))
        else:
            s_new = float(np.mean(q) + self.z * np.std(q))
        s = np.r_[q, s_new]
        return np.exp(self.kappa * (s - s.max()))


def map_new_score(view, w_u: int, q: float) -> float:
    """Quantile q of what a map place scores against the map's other places: per map keyframe its best
    similarity to a map node more than w_u keyframes away (nodes the belief does not count as near)."""
    d = view.desc[: view.n_map]
    s = d @ d.T
    i = np.arange(view.n_map)
    s[np.abs(i[:, None] - i[None, :]) <= w_u] = -np.inf
    best = s.max(axis=1)
    return float(np.quantile(best[np.isfinite(best)], q))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("split", help="a split folder")
    ap.add_argument("variants", help="comma-separated RULE:VALUE, RULE one of " + ", ".join(RULES))
    ap.add_argument("jobs", type=int, nargs="?", default=1, help="local processes (default 1)")
    args = ap.parse_args()
    if args.jobs < 1:
        ap.error(f"jobs: {args.jobs} is not a number of processes (1 or more)")
    specs = [x.split(":") for x in args.variants.split(",")]
    if any(len(x) != 2 or x[0] not in RULES for x in specs):
        ap.error(f"variants: {args.variants!r} is not RULE:VALUE,… with RULE one of {', '.join(RULES)}")
    try:
        mappers = [NewStatePBU(rule=r, z=float(z), name=f"{r}{float(z):g}") for r, z in specs]
    except ValueError:
        ap.error(f"variants: {args.variants!r} has a VALUE that is not a number")
    try:
        run = tb.evaluate(args.split, mappers, suite="topobench", jobs=args.jobs)
    except InputError as exc:
        print(f"pbu-new-state: error: {exc}", file=sys.stderr)
        sys.exit(2)
    print(run.table())
    for m in mappers:
        print(f"{m.name}: {tuning_line(run.summary(m.name))}")


def tuning_line(summary) -> str:
    """The best BLA over τ on every case (val + test) with its τ, and the best test P.O. accuracy."""
    def k_n(fig):
        return [[fig.rates[t].k, fig.rates[t].n] for t in CASE_TYPES]

    counts = np.array([np.add(k_n(r.val), k_n(r.test)) for r in summary.sweep])   # (τ, type, k/n)
    every = bla(counts[..., 0], counts[0, :, 1])
    po = [r.test.rates["P.O."] for r in summary.sweep]
    best_po = max(r.k for r in po) / po[0].n if po[0].n else float("nan")
    if np.all(np.isnan(every)):
        return f"BLA on every case undefined (a type has no case); best test P.O. {best_po:.3f}"
    i = int(np.nanargmax(every))
    return f"best BLA on every case {every[i]:.3f} at τ {summary.sweep[i].tau:g}; best test P.O. {best_po:.3f}"


if __name__ == "__main__":
    main()
