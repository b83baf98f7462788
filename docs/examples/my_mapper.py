"""Evaluate your own mapper from Python: define it in a few lines, run it beside a baseline, save
the run folder that `topobench report` and `topobench inspect` read.

    python docs/examples/my_mapper.py [SPLIT] [RUN]

(default: the example split shipped with the tests, and out/my-run). A mapper sees only what DESIGN
§3 allows — descriptors, similarities, images, odometry, the split's parameters — and answers every
threshold τ of a grid in one pass: here, by numpy broadcasting over `taus`.
"""

import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np

import topobench_sim as tb


@dataclass(frozen=True)
class TwoFrameVote:
    """Greedy matching on the mean similarity of the last two test keyframes to a node and its
    predecessor: a look-alike must fool two consecutive keyframes, not one."""

    name: str = "two-frame-vote"
    score_range: tuple = (0.0, 1.0)
    score_label: str = "two-keyframe similarity"

    def run(self, view: "tb.CaseView", taus: np.ndarray) -> "tb.MapperOutput":
        sim = view.sim[view.n_inter - 1:] if view.n_inter else np.vstack([view.test_sim[:1], view.test_sim])
        pair = (sim[1:, 1:] + sim[:-1, :-1]) / 2           # (L, N+I−1): keyframe t at node j, t−1 at j−1
        best = np.argmax(pair, axis=1) + 1
        score = pair[np.arange(len(best)), best - 1]
        per_frame = tb.hold_last(score[None, :] >= taus[:, None], best)   # (τ, L): accept, else hold
        return tb.MapperOutput(per_frame[:, -1], per_frame)


def main() -> None:
    split = Path(sys.argv[1]) if len(sys.argv) > 1 else Path(__file__).parents[2] / "tests" / "data" / "example-split"
    out = Path(sys.argv[2]) if len(sys.argv) > 2 else Path("out/my-run")
    # The example split's descriptors are numerical stand-ins: its mappers see them ("reference"). On a
    # generated split leave `model` out: the learned mappers then see the shipped mapping model.
    run = tb.evaluate(split, ["gm", TwoFrameVote()], model="reference")
    print(run.table())
    print(f"BLA_max of {TwoFrameVote.name}: {run.summary(TwoFrameVote.name).headline.bla:.3f}")
    run.save(out, force=True)
    print(f"wrote {out} (topobench report {out} --out REPORT; topobench inspect {out} --mapper two-frame-vote "
          "--failures --out failures.rrd)")


if __name__ == "__main__":
    main()
