"""Twins as the default VPR model sees them: f = 1 scores like the same place; lower f lower."""

import numpy as np
import pytest

from topobench_sim.render import camera_model
from topobench_sim.render.pyrender_backend import PyrenderRenderer
from topobench_sim.vpr import get_model
from topobench_sim.world import Condition, SceneRecipe, TwinSpec, build_world
from tests.conftest import plain_camera

FIDELITIES = (1.0, 0.75, 0.5, 0.25, 0.0)


@pytest.fixture(scope="module")
def scores():
    recipe = SceneRecipe(name="twins", layout="corridor", size=(36.0, 12.0), seed=4, rooms=12, furniture_density=0.8,
                         camera=plain_camera(160, 120), style="procedural",
                         twins=tuple(TwinSpec("room-0", f"room-{2 * (i + 1)}", f) for i, f in enumerate(FIDELITIES)))
    world = build_world(recipe)
    model = get_model("effnet-lite0-gem")
    cam = camera_model(recipe.camera)

    def views(rid):
        cx, cy = world.plan.region(rid).center
        return np.array([(cx + dx, cy + dy, 1.3, yaw) for dx, dy, yaw in
                         [(-1, 0.5, 0.3), (1, 0.5, 2.0), (0, 1, -1.2), (0.5, -0.8, 1.97), (-1.5, 0, 3.1)]])

    day = PyrenderRenderer(world, Condition("day"), cam)
    dimmer = PyrenderRenderer(world, Condition("day", intensity=0.8, tint=(1.0, 0.9, 0.8)), cam)
    src = model.embed(day.render(views("room-0")))
    out = {"same place, dimmer": np.sum(src * model.embed(dimmer.render(views("room-0"))), axis=1),
           "other room": np.sum(src * model.embed(day.render(views("room-1"))), axis=1)}
    for i, f in enumerate(FIDELITIES):
        out[f] = np.sum(src * model.embed(day.render(views(f"room-{2 * (i + 1)}"))), axis=1)
    return out


def test_exact_twin_scores_almost_as_high_as_the_same_place(scores):
    assert scores[1.0].mean() >= scores["same place, dimmer"].mean() - 0.02
    assert scores[1.0].mean() > scores["other room"].mean() + 0.2


def test_lower_fidelity_scores_lower_on_average(scores):
    means = [scores[f].mean() for f in FIDELITIES]
    assert means[0] > means[2] > means[4]
    assert np.corrcoef(FIDELITIES, means)[0, 1] > 0.9
    assert means[-1] > scores["other room"].mean()  # a fully changed twin still shares the layout
