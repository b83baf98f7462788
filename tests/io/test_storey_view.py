"""A mapper is never told the storey (DESIGN §3: what a mapper sees has no poses): raising a test
traversal's frames by a storey's height changes nothing of any case's view — not its descriptors,
similarities, odometry or images — only what the scorer and verify read."""

import shutil

import numpy as np

from topobench_sim.io.split_view import SplitData, traversal_poses
from topobench_sim.io.traversal import frames_csv_text, read_frames


def test_the_height_of_the_frames_reaches_no_mapper(example_split, tmp_path):
    split = tmp_path / "split"
    shutil.copytree(example_split, split)
    for folder in sorted((split / "traversals").iterdir()):
        if folder.name.endswith("-map"):
            continue
        frames = read_frames(folder / "frames.csv")
        raised = tuple(type(f)(f.index, f.t, f.image, f.x, f.y, f.z + 3.9, f.yaw, f.s) for f in frames)
        (folder / "frames.csv").write_text(frames_csv_text(raised))
    before, after = SplitData(example_split), SplitData(split)
    for case in before.split.cases:
        a, b = before.view(case), after.view(case)
        assert np.array_equal(a.desc, b.desc) and np.array_equal(a.sim, b.sim)
        assert np.array_equal(a.odometry, b.odometry) and a.image_keys == b.image_keys
    names = sorted(p.name for p in (split / "traversals").iterdir())
    test = next(n for n in names if not n.endswith("-map"))
    z0, z1 = traversal_poses(example_split, [test])[test].z, traversal_poses(split, [test])[test].z
    assert np.allclose(z1 - z0, 3.9)  # the scorer's poses carry it
