"""Odometry drift (routes/plan.py): a traversal's systematic errors, drawn once, accumulate along a
long straight and around UMBmark's square as the closed forms say — mean and spread over many
seeds — and the defaults return from the 4 m square with the calibrated 2% of the distance."""

import json
import math
import shutil
import zlib
from dataclasses import replace

import numpy as np

from topobench_sim.io.split import read_split
from topobench_sim.io.split_view import SplitData
from topobench_sim.records import NO_DRIFT, OdometryNoise
from topobench_sim.routes import OdometryBias, noisy_step, traversal_bias

WHITE_ONLY = OdometryNoise(**{**OdometryNoise().__dict__, **NO_DRIFT})


def _drive(poses, noise, seed, bias):
    """Integrate the odometry of consecutive (x, y, yaw) poses; every pose the odometry believes."""
    x, y, th = poses[0]
    out = [(x, y, th)]
    for k in range(1, len(poses)):
        (px, py, pt), (cx, cy, ct) = poses[k - 1], poses[k]
        dx, dy, dth = noisy_step((px, py), pt, (cx, cy), ct, noise, (seed, 7, k - 1, k), bias)
        x, y, th = x + math.cos(th) * dx - math.sin(th) * dy, y + math.sin(th) * dx + math.cos(th) * dy, th + dth
        out.append((x, y, th))
    return np.array(out)


def test_drift_is_drawn_once_per_traversal_with_the_model_s_spread():
    noise = OdometryNoise()
    assert traversal_bias(noise, (3, 11)) == traversal_bias(noise, (3, 11))
    assert traversal_bias(noise, (3, 11)) != traversal_bias(noise, (3, 12)) != traversal_bias(noise, (4, 11))
    assert traversal_bias(WHITE_ONLY, (3, 11)) == OdometryBias()
    draws = np.array([[b.scale, b.turn_scale, b.yaw_per_m] for b in (traversal_bias(noise, (s, 5)) for s in range(3000))])
    np.testing.assert_allclose(draws.std(axis=0), [noise.scale, noise.turn_scale, noise.yaw_per_m], rtol=0.05)
    assert np.all(np.abs(draws.mean(axis=0)) < 3 * draws.std(axis=0) / math.sqrt(3000))
    # A traversal's drift is not any of its steps' white-noise draws (different seed words).
    step = noisy_step((0, 0), 0.0, (0.5, 0), 0.0, replace(WHITE_ONLY, trans=1.0, trans_floor=0), (3, 11, 0, 0))
    assert not math.isclose((step[0] - 0.5) / 0.5, traversal_bias(OdometryNoise(1, 0, 0, 0, 1, 1, 1), (3, 11)).scale)


def test_a_long_straight_drifts_as_the_closed_form_says():
    n, step = 120, 0.5  # 60 m, checked at 30 m and at 60 m
    noise = OdometryNoise(trans=0.01, trans_floor=0.002, rot=0.0, rot_floor=0.001, scale=0.02, turn_scale=0.0126,
                          yaw_per_m=0.001)
    poses = [(k * step, 0.0, 0.0) for k in range(n + 1)]
    seeds = range(400)
    ends = np.array([_drive(poses, noise, s, traversal_bias(noise, (s, 1)))[[n // 2, n]] for s in seeds])
    st = noise.trans * step + noise.trans_floor
    for j, m in enumerate((n // 2, n)):
        err_x = ends[:, j, 0] - m * step  # along the route: the scale error, and white noise
        err_y = ends[:, j, 1]             # across it: the heading, bent by the yaw bias and by white yaw noise
        sd_x = math.sqrt((noise.scale * m * step) ** 2 + m * st ** 2)
        sd_y = math.sqrt((noise.yaw_per_m * step ** 2 * m * (m - 1) / 2) ** 2
                         + (noise.rot_floor * step) ** 2 * sum(i * i for i in range(m)) + m * st ** 2)
        for err, sd in ((err_x, sd_x), (err_y, sd_y)):
            assert abs(err.mean()) < 3.5 * sd / math.sqrt(len(seeds)), (m, err.mean(), sd)
            assert abs(err.std() / sd - 1) < 0.12, (m, err.std(), sd)
    # The lateral drift grows with the square of the distance: 4× from 30 to 60 m (white noise aside).
    assert 3.3 < ends[:, 1, 1].std() / ends[:, 0, 1].std() < 4.2


def _square(side: float, step: float, direction: int):
    """UMBmark's path: `side` m legs driven in `step` m steps, turning 90° on the spot at each corner."""
    poses, x, y, th = [(0.0, 0.0, 0.0)], 0.0, 0.0, 0.0
    for _ in range(4):
        for _ in range(round(side / step)):
            x, y = x + step * math.cos(th), y + step * math.sin(th)
            poses.append((x, y, th))
        th += direction * math.pi / 2
        poses.append((x, y, th))
    return poses


def test_the_umbmark_square_returns_as_the_closed_form_says_and_as_calibrated():
    side = 4.0
    systematic = replace(OdometryNoise(), trans=0.0, trans_floor=0.0, rot=0.0, rot_floor=0.0)  # UMBmark's part
    errors = {+1: [], -1: []}
    for s in range(400):
        bias = traversal_bias(systematic, (s, 2))
        alpha, beta = bias.turn_scale * math.pi / 2, bias.yaw_per_m * side  # per corner, per leg
        for direction in (+1, -1):
            end = _drive(_square(side, 0.5, direction), systematic, s, bias)[-1]
            r = math.hypot(end[0], end[1])
            # Linearised: the heading error after k legs is k(β ± α); the return error 2√2·side·|β ± α|,
            # the errors adding in one direction and cancelling in the other; the distance scale closes.
            # (Second-order terms grow with the error itself: the bound allows for them.)
            expected = 2 * math.sqrt(2) * side * abs(beta + direction * alpha)
            assert abs(r - expected) < (0.02 + 2 * abs(beta + direction * alpha)) * expected + 0.005, (s, direction, r, expected)
            errors[direction].append(r)
    # The calibration: the RMS return error of a 16 m square is 0.317 m, the uncalibrated LabMate's 2%.
    for direction, rs in errors.items():
        rms = math.sqrt(np.mean(np.square(rs)))
        assert abs(rms - 0.317) < 0.035, (direction, rms)


def test_a_split_json_without_drift_fields_reads_as_made_without_drift(example_split, tmp_path):
    assert read_split(example_split).params.odometry == OdometryNoise()  # a current split writes all seven
    old = tmp_path / "old"
    shutil.copytree(example_split, old)
    doc = json.loads((old / "split.json").read_text())
    for key in NO_DRIFT:
        del doc["odometry"][key]
    (old / "split.json").write_text(json.dumps(doc, indent=2))
    params = read_split(old).params
    assert params.odometry == WHITE_ONLY
    data, new = SplitData(old), SplitData(example_split)
    case = next(c for c in data.split.cases if c.intermediate.frames)
    frames = data.frames(case.test.traversal)
    rows = list(case.intermediate.frames) + list(case.test.frames)
    odo = data.odometry(case)[len(case.map.frames) + 1:]
    white = []
    for a, b in zip(rows[:-1], rows[1:]):
        p, c = frames[a], frames[b]
        seed = (params.seed, zlib.crc32(case.test.traversal.encode()), a, b)
        white.append(noisy_step((p.x, p.y), p.yaw, (c.x, c.y), c.yaw, WHITE_ONLY, seed))
    assert np.array_equal(odo, np.array(white))  # exactly the readings it was scored with before drift
    assert data.drift(case.test.traversal) == OdometryBias()
    assert new.drift(case.test.traversal) != OdometryBias()
    assert not np.array_equal(new.odometry(case)[len(case.map.frames) + 1:], odo)
