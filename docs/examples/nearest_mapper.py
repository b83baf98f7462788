"""An example third-party mapper: accept the best node when it beats the runner-up outside a 5-node
window by a margin (a ratio test). Register it in your package's pyproject.toml:

    [project.entry-points."topobench_sim.mappers"]
    ratio-test = "nearest_mapper:RatioTest"

then `topobench evaluate SPLIT --mappers ratio-test --out RUN`.
"""

from dataclasses import dataclass

import numpy as np

from topobench_sim.mappers import CaseView, MapperOutput
from topobench_sim.mappers.base import hold_last


@dataclass(frozen=True)
class RatioTest:
    window: int = 5
    name: str = "ratio-test"
    score_range: tuple = (0.0, 1.0)

    def run(self, view: CaseView, taus: np.ndarray) -> MapperOutput:
        sim = view.test_sim
        best = np.argmax(sim, axis=1)
        margin = np.empty(len(best))
        for t, j in enumerate(best):
            far = np.abs(np.arange(sim.shape[1]) - j) > self.window
            second = sim[t, far].max() if far.any() else -1.0
            margin[t] = sim[t, j] - second
        per_frame = hold_last(margin[None, :] > taus[:, None], best)  # one pass over every τ
        return MapperOutput(per_frame[:, -1], per_frame)
