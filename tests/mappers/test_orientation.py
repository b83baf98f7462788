"""Score orientation (DESIGN §3): for every built-in mapper a larger τ never accepts more, so the number
of cases answered (pred ≠ −1) does not rise along the τ grid. RatSLAM's decisions change its map, so
its count may wiggle by one case."""

import numpy as np
import pytest

from topobench_sim.mappers import BUILTINS, default_taus, get_mapper
from topobench_sim.mappers.base import score_label

from .conftest import make_view
from .test_fabmap_ratslam import drawn


def _views() -> list:
    """Small cases with images, descriptors and odometry: revisits and novel tests, kidnapped and loop."""
    views = []
    for seed in range(4):
        rng = np.random.default_rng(seed)
        n_map, n_inter = 12, 3 if seed % 2 else 0
        imgs = [drawn(200 * seed + k, "shapes", (48, 64)) for k in range(n_map + n_inter)]
        desc = rng.normal(size=(n_map + n_inter, 32))
        if seed < 2:  # a revisit of map keyframes 3…8
            src = list(range(3, 9))
            imgs += [np.clip(imgs[k].astype(int) + rng.integers(-6, 7, imgs[k].shape), 0, 255).astype(np.uint8)
                     for k in src]
            test = desc[src] + 0.6 * rng.normal(size=(6, 32))
        else:         # a novel place, made of other drawings
            imgs += [drawn(5000 + 10 * seed + k, "lines", (48, 64)) for k in range(6)]
            test = rng.normal(size=(6, 32))
        odo = np.zeros((n_map + n_inter + 6, 3))
        odo[1:, 0] = 1.0
        odo[n_map] = odo[n_map + n_inter] = 0.0
        views.append(make_view(desc[:n_map], test, desc[n_map:] if n_inter else None, odometry=odo, images=imgs))
    return views


@pytest.fixture(scope="module")
def views():
    return _views()


@pytest.mark.parametrize("name", sorted(BUILTINS))
def test_a_larger_tau_never_answers_more_cases(name, views):
    mapper = get_mapper(name)
    if hasattr(mapper, "fit"):
        mapper = mapper.fit(None)
    taus = default_taus(mapper, 11 if name == "ratslam" else 41)
    answered = np.sum([mapper.run(v, taus).pred != -1 for v in views], axis=0)
    slack = 1 if name == "ratslam" else 0
    assert all(answered[i] <= answered[:i].min() + slack for i in range(1, len(taus))), answered.tolist()
    assert answered[0] > 0, "the most permissive τ answers something"
    assert score_label(mapper) != "score"
