"""PBU with other rules for what its "not mapped" state scores (docs/baselines.md, "A new place on the
row's own scale"): the fixed similarity s_new, or the keyframe's row — mean + z sd, or median + z robust
sd (1.4826 · MAD) — run on one split beside each other through the Python API; prints Table II.

    python scripts/pbu-new-state.py SPLIT fixed:0.25,mean:2,med:1.5 [JOBS]
"""

import sys
from dataclasses import dataclass

import numpy as np

import topobench_sim as tb
from topobench_sim.mappers.learned import BeliefUpdate


@dataclass(frozen=True)
class NewStatePBU(BeliefUpdate):
    """The shipped PBU whose new state scores by `rule` ("fixed", "mean", "med") with value `z`."""

    rule: str = "fixed"
    z: float = 0.25
    name: str = "pbu-variant"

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


def main() -> None:
    split, specs = sys.argv[1], [x.split(":") for x in sys.argv[2].split(",")]
    mappers = [NewStatePBU(rule=r, z=float(z), name=f"{r}{float(z):g}") for r, z in specs]
    run = tb.evaluate(split, mappers, suite="topobench", jobs=int(sys.argv[3]) if len(sys.argv) > 3 else 1)
    print(run.table())


if __name__ == "__main__":
    main()
