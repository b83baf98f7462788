"""What a mapper sees of a case (DESIGN §3): no answers within reach, odometry from the split's noise
model, continuous from the intermediate stretch into the test."""

import dataclasses
import functools
import math
import types
from pathlib import Path

import numpy as np

from topobench_sim.io.split_view import SplitData
from topobench_sim.records import Case
from topobench_sim.routes import relative_step


def _reachable(obj, seen=None, depth=0):
    """Every object reachable from `obj` through attributes (private ones and slots too), items,
    dataclass fields, closures, bound arguments and default values — stopping at modules, classes and
    functions' globals, which are the program, not the view."""
    seen = set() if seen is None else seen
    if id(obj) in seen or depth > 8 or isinstance(obj, (type, types.ModuleType)):
        return
    seen.add(id(obj))
    yield obj
    if isinstance(obj, (str, bytes, int, float, bool, np.ndarray)) or obj is None:
        return
    if isinstance(obj, dict):
        children = list(obj.keys()) + list(obj.values())
    elif isinstance(obj, (list, tuple, set, frozenset)):
        children = list(obj)
    elif isinstance(obj, functools.partial):
        children = [obj.func, *obj.args, *obj.keywords.values()]
    elif isinstance(obj, types.FunctionType):
        children = [c.cell_contents for c in obj.__closure__ or ()] + list(obj.__defaults__ or ())
    elif isinstance(obj, types.MethodType):
        children = [obj.__self__, obj.__func__]
    else:
        names = set(getattr(obj, "__dict__", {})) | {n for k in type(obj).__mro__ for n in getattr(k, "__slots__", ())}
        children = [getattr(obj, a) for a in sorted(names) if a != "__weakref__" and hasattr(obj, a)]
    for c in children:
        yield from _reachable(c, seen, depth + 1)


def test_a_plug_in_cannot_reach_the_answers(example_split):
    data = SplitData(example_split)
    for case in data.split.cases[:6]:
        view = data.view(case)
        poses, s = data.geometry(case)
        for obj in _reachable(view):
            assert not isinstance(obj, (Case, Path)), type(obj)
            if isinstance(obj, str):
                assert str(example_split) not in obj and case.id not in obj and case.type not in obj
            if isinstance(obj, np.ndarray) and obj.ndim == 2 and obj.shape[1] in (2, 3):
                assert not np.allclose(obj, poses[:, : obj.shape[1]]), "poses in the view"
        names = {f.name for f in dataclasses.fields(view)}
        assert not names & {"case", "gt", "type", "route_to_gt", "distractor", "poses", "s", "image_paths", "training"}
        assert view.image(len(view.image_keys) - 1).ndim == 3  # images still come, by index


def test_odometry_is_continuous_from_the_intermediate_stretch_into_the_test(example_split):
    data = SplitData(example_split)
    loop = next(c for c in data.split.cases if c.variant == "loop" and c.intermediate.frames)
    odo = data.odometry(loop)
    n, i = len(loop.map.frames), len(loop.intermediate.frames)
    assert np.allclose(odo[0], 0) and np.allclose(odo[n], 0)  # the map's start and the intermediate's start
    assert not np.allclose(odo[n + i], 0)  # the first test keyframe continues from the last intermediate one
    frames = data.frames(loop.test.traversal)
    p, c = frames[loop.intermediate.frames[-1]], frames[loop.test.frames[0]]
    true = relative_step((p.x, p.y), p.yaw, (c.x, c.y), c.yaw)
    noise = data.split.params.odometry
    assert math.hypot(odo[n + i][0] - true[0], odo[n + i][1] - true[1]) < 5 * (noise.trans * 1.0 + noise.trans_floor)
    # The kidnapped variant of the same window starts the test cold; the same step reads the same in both.
    kid = next(c for c in data.split.cases if c.variant == "kidnapped" and c.test == loop.test)
    kodo = data.odometry(kid)
    assert np.allclose(kodo[len(kid.map.frames)], 0)
    assert np.array_equal(kodo[len(kid.map.frames) + 1:], odo[n + i + 1:])
    assert not np.array_equal(odo[n + i + 1:, 0], np.round(odo[n + i + 1:, 0]))  # noisy, not the ground truth


def test_images_survive_copies_and_refuse_to_travel_without_the_split(example_split):
    import copy
    import gc
    import pickle

    import pytest

    data = SplitData(example_split)
    view = data.view(data.split.cases[0])
    copied = copy.deepcopy(view)  # a mapper may copy the view it got
    first = view.image(0)
    del view
    gc.collect()
    assert np.array_equal(copied.image(0), first)
    with pytest.raises(TypeError, match="only in the process that read the split"):
        pickle.dumps(copied.images)
