"""RatSLAM's vectorised implementation answers exactly what the pre-optimisation one did.

`RatSLAM` below (with `_State` and its `_MAP_PHASE` memo) is the pre-optimisation implementation,
kept verbatim as a brute-force oracle: one Python state per group of thresholds, deep-copied at a
split, each group comparing its own template list. The tests run both over the full 101-threshold
grid on fixed cases made here (drawn images, odometry around loops, loop-variant views with
intermediate keyframes, views whose τ groups split many times) and require equal `pred`,
`per_frame` and graphs. benchmarks/ratslam.py imports the oracle from here to time both.
"""

from __future__ import annotations

import copy
import math
from dataclasses import dataclass, field
from pathlib import Path

import cv2
import numpy as np
import pytest
from scipy.ndimage import gaussian_filter

from topobench_sim.mappers import ratslam as fast
from topobench_sim.mappers.base import CaseView, MapperOutput, default_taus
from topobench_sim.vpr.classical import RatSLAMTemplate

from .conftest import make_view


# ---- the oracle: the implementation before vectorisation, verbatim ---------------------------------------
@dataclass
class _State:
    templates: list[np.ndarray] = field(default_factory=list)
    template_cells: list[tuple[float, float, float]] = field(default_factory=list)
    cells: np.ndarray | None = None                       # (θ, y, x) activity, sums to 1
    exp_cells: list[tuple[int, int, int]] = field(default_factory=list)
    exp_template: list[int] = field(default_factory=list)
    exp_origin: list[int] = field(default_factory=list)   # stream index of the keyframe that created it
    exp_xy: list[list[float]] = field(default_factory=list)
    links: list[tuple[int, int, float, float]] = field(default_factory=list)
    active: int = -1
    odo_xy: tuple[float, float, float] = (0.0, 0.0, 0.0)  # dead-reckoned pose (x, y, yaw)


_MAP_PHASE: dict[tuple, list] = {}  # (mapper, map key, τ grid) → the states after the map phase


@dataclass(frozen=True)
class RatSLAM:
    """RatSLAM with its template-match threshold swept over `score_range` (τ = −(largest accepted error))."""

    size_xy: int = 11
    size_th: int = 36
    cell_m: float = 0.5
    shift: int = 5
    inject: float = 0.15
    global_inhibition: float = 2e-5
    exp_threshold: float = 2.0
    name: str = "ratslam"
    score_range: tuple[float, float] = (-0.2, 0.0)
    score_label: str = "−template error"

    # -- components ---------------------------------------------------------------------------------
    def _template(self, img: np.ndarray) -> np.ndarray:
        t = RatSLAMTemplate().template(img).astype(np.float64)
        return t - t.mean() + 0.5

    def _errors(self, t: np.ndarray, stored: list[np.ndarray]) -> np.ndarray:
        """Mean absolute difference to each stored template, minimised over horizontal shifts."""
        if not stored:
            return np.zeros(0)
        s = np.stack(stored)
        w = t.shape[1]
        best = np.full(len(stored), np.inf)
        for k in range(-self.shift, self.shift + 1):
            a = t[:, max(0, k): w + min(0, k)]
            b = s[:, :, max(0, -k): w - max(0, k)]
            best = np.minimum(best, np.abs(b - a[None]).mean(axis=(1, 2)))
        return best

    def _fresh(self) -> _State:
        st = _State()
        st.cells = np.zeros((self.size_th, self.size_xy, self.size_xy))
        st.cells[0, self.size_xy // 2, self.size_xy // 2] = 1.0
        return st

    def _path_integrate(self, st: _State, dx: float, dy: float, dyaw: float) -> None:
        c = st.cells
        # Rotation: shift along θ by dyaw in cells (linear interpolation between neighbours).
        r = dyaw / (2 * math.pi / self.size_th)
        k = math.floor(r)
        f = r - k
        c = (1 - f) * np.roll(c, k, axis=0) + f * np.roll(c, k + 1, axis=0)
        # Translation: every θ layer moves along its own heading by the distance travelled, all layers
        # at once as a Fourier phase shift (periodic, like the network).
        v = math.hypot(dx, dy) / self.cell_m * (1 if dx >= 0 else -1)
        if abs(v) > 1e-9:
            ang = 2 * np.pi * np.arange(self.size_th) / self.size_th
            k = np.fft.fftfreq(self.size_xy)
            phase = np.exp(-2j * np.pi * (k[None, None, :] * (v * np.cos(ang))[:, None, None]
                                          + k[None, :, None] * (v * np.sin(ang))[:, None, None]))
            c = np.maximum(np.fft.ifft2(np.fft.fft2(c, axes=(1, 2)) * phase, axes=(1, 2)).real, 0.0)
        st.cells = c
        # Dead reckoning for the experience map.
        x, y, yaw = st.odo_xy
        st.odo_xy = (x + math.cos(yaw) * dx - math.sin(yaw) * dy, y + math.sin(yaw) * dx + math.cos(yaw) * dy, yaw + dyaw)

    def _attractor(self, st: _State) -> None:
        c = gaussian_filter(st.cells, sigma=1.0, mode="wrap", truncate=3.0)          # 7³ excitation
        c = c - 0.5 * gaussian_filter(c, sigma=math.sqrt(2.0), mode="wrap", truncate=1.5)  # 5³ inhibition
        c = np.maximum(c - self.global_inhibition, 0.0)
        total = c.sum()
        st.cells = c / total if total > 0 else self._fresh().cells

    def _peak(self, st: _State) -> tuple[int, int, int]:
        th, y, x = np.unravel_index(int(np.argmax(st.cells)), st.cells.shape)
        return int(x), int(y), int(th)

    def _cell_distance(self, a, b) -> float:
        d = []
        for (u, v, n) in ((a[0], b[0], self.size_xy), (a[1], b[1], self.size_xy), (a[2], b[2], self.size_th)):
            e = abs(u - v) % n
            d.append(min(e, n - e))
        return math.sqrt(d[0] ** 2 + d[1] ** 2 + (d[2] * self.size_xy / self.size_th) ** 2)

    def _experience(self, st: _State, template: int, created_template: bool, origin: int) -> None:
        peak = self._peak(st)
        found = -1
        if not created_template:
            best = self.exp_threshold
            for e, (cell, tmpl) in enumerate(zip(st.exp_cells, st.exp_template)):
                if tmpl == template:
                    dist = self._cell_distance(cell, peak)
                    if dist <= best:
                        found, best = e, dist
        x, y, _ = st.odo_xy
        if found < 0:
            st.exp_cells.append(peak)
            st.exp_template.append(template)
            st.exp_origin.append(origin)
            st.exp_xy.append([x, y])
            found = len(st.exp_cells) - 1
        if st.active >= 0 and found != st.active:
            px, py = st.exp_xy[st.active]
            st.links.append((st.active, found, x - px, y - py))
        st.active = found

    def _relax(self, st: _State, loops: int = 10, correction: float = 0.5) -> None:
        """Experience-map relaxation: pull linked experiences towards their odometric offsets."""
        if not st.links:
            return
        xy = np.array(st.exp_xy)
        for _ in range(loops):
            for a, b, dx, dy in st.links:
                err = (xy[a] + [dx, dy]) - xy[b]  # where b should be, seen from a, minus where it is
                xy[a] -= 0.5 * correction * err
                xy[b] += 0.5 * correction * err
        st.exp_xy = xy.tolist()

    # -- one pass over the τ grid ---------------------------------------------------------------------
    def _step(self, groups: list[tuple[np.ndarray, _State]], taus: np.ndarray, tmpl: np.ndarray,
              odo: np.ndarray, origin: int) -> list[tuple[np.ndarray, _State]]:
        out = []
        for idx, st in groups:
            self._path_integrate(st, *odo)
            err = self._errors(tmpl, st.templates)
            j = int(np.argmin(err)) if len(err) else -1
            match = -err[j] >= taus[idx] if j >= 0 else np.zeros(len(idx), bool)
            parts = [(idx[match], st, True), (idx[~match], st, False)]
            if match.any() and (~match).any():
                parts[1] = (idx[~match], copy.deepcopy(st), False)
            for sub, state, matched in parts:
                if len(sub) == 0:
                    continue
                if matched:
                    x, y, th = state.template_cells[j]
                    state.cells[int(th), int(y), int(x)] += self.inject
                    template, created = j, False
                else:
                    state.templates.append(tmpl)
                    state.template_cells.append(tuple(float(v) for v in (self._peak(state))))
                    template, created = len(state.templates) - 1, True
                self._attractor(state)
                self._experience(state, template, created, origin)
                out.append((sub, state))
        return out

    def run(self, view: CaseView, taus: np.ndarray) -> MapperOutput:  # noqa: D102
        taus = np.asarray(taus, float)
        key = (self, view.map_key(), taus.tobytes())
        if key not in _MAP_PHASE:
            groups = [(np.arange(len(taus)), self._fresh())]
            for k in range(view.n_map):
                groups = self._step(groups, taus, self._template(view.image(k)), view.odometry[k], k)
            _MAP_PHASE.clear()  # one map's state: what the map phase depends on is the key
            _MAP_PHASE[key] = groups
        groups = [(idx, copy.deepcopy(st)) for idx, st in _MAP_PHASE[key]]
        per_frame = np.full((len(taus), view.n_test), -1, dtype=np.int64)
        n_prior = view.n_prior
        for k in range(view.n_map, view.n_map + view.n_inter + view.n_test):
            groups = self._step(groups, taus, self._template(view.image(k)), view.odometry[k], k)
            t = k - n_prior
            if t >= 0:
                for idx, st in groups:
                    origin = st.exp_origin[st.active]
                    per_frame[idx, t] = origin if origin < n_prior else -1
        graphs = [None] * len(taus)
        for idx, st in groups:
            self._relax(st)
            nodes = np.array(st.exp_origin)
            edges = np.array([(a, b) for a, b, _, _ in st.links], dtype=np.int64).reshape(-1, 2)
            for i in idx:
                graphs[i] = (nodes, edges)
        return MapperOutput(per_frame[:, -1], per_frame, graphs)


OracleRatSLAM = RatSLAM
_ORACLE_MAP_PHASE = _MAP_PHASE


# ---- fixed cases ----------------------------------------------------------------------------------------
def _drawn(seed: int, size=(60, 120)) -> np.ndarray:
    """Random filled rectangles on grey (as tests/mappers/test_fabmap_ratslam.py draws them)."""
    rng = np.random.default_rng(seed)
    img = np.full((*size, 3), 128, np.uint8)
    for _ in range(40):
        c = tuple(int(v) for v in rng.integers(0, 256, 3))
        x, y = int(rng.integers(0, size[1])), int(rng.integers(0, size[0]))
        w, h = int(rng.integers(6, 24)), int(rng.integers(6, 24))
        cv2.rectangle(img, (x, y), (x + w, y + h), c, -1)
    return img


def _seen_again(img: np.ndarray, rng, noise: float, shift: int = 0, gain: float = 1.0) -> np.ndarray:
    """The same place seen again: shifted sideways by `shift` pixels, brightness × gain, pixel noise."""
    out = np.roll(img.astype(float), shift, axis=1) * gain + rng.normal(0, noise, img.shape)
    return np.clip(out, 0, 255).astype(np.uint8)


def _odometry(n: int, rng, turn_every: int = 4, turn: float = np.pi / 2, noise: float = 0.02,
              starts: tuple[int, ...] = (0,)) -> np.ndarray:
    """Forward steps of about 1 m with a turn every few keyframes; zero where a traversal starts."""
    odo = np.zeros((n, 3))
    for k in range(n):
        if k in starts:
            continue
        odo[k] = (1.0 + rng.normal(0, noise), rng.normal(0, noise),
                  (turn if k % turn_every == 0 else 0.0) + rng.normal(0, noise))
    return odo


def _case(imgs: list, n_map: int, n_inter: int, odo: np.ndarray) -> CaseView:
    eye = np.eye(len(imgs), len(imgs) + 1)
    return make_view(eye[:n_map], eye[n_map + n_inter:], eye[n_map:n_map + n_inter] if n_inter else None,
                     odometry=odo, images=imgs)


def loop_revisit(seed: int, n_map: int = 16, n_test: int = 6) -> CaseView:
    """A square loop, driven again from the start with a little noise (kidnapped variant)."""
    rng = np.random.default_rng(seed)
    places = [_drawn(1000 * seed + k) for k in range(n_map)]
    test = [_seen_again(places[k % n_map], rng, 4.0) for k in range(n_test)]
    return _case(places + test, n_map, 0, _odometry(n_map + n_test, rng, starts=(0, n_map)))


def graded(seed: int, n_map: int = 24, n_test: int = 10) -> CaseView:
    """Look-alikes at graded strength inside the map and in the test (noise, sideways shift, brightness),
    so template errors spread over the whole τ range and the threshold groups split many times."""
    rng = np.random.default_rng(seed)
    base = [_drawn(2000 * seed + k) for k in range(n_map // 3)]
    places = []
    for k in range(n_map):
        b = base[k % len(base)]
        places.append(b if k < len(base) else _seen_again(b, rng, 6.0 * (k // len(base)) + 3 * rng.random(),
                                                          int(rng.integers(-3, 4)), 1.0 + 0.1 * rng.normal()))
    test = [_seen_again(places[int(rng.integers(0, n_map))], rng, 2.0 + 25.0 * rng.random(), int(rng.integers(-4, 5)),
                        1.0 + 0.15 * rng.normal()) for _ in range(n_test)]
    odo = _odometry(n_map + n_test, rng, turn_every=3, turn=0.7, noise=0.1, starts=(0, n_map))
    return _case(places + test, n_map, 0, odo)


def loop_variant(seed: int, n_map: int = 18, n_inter: int = 8, n_test: int = 8) -> CaseView:
    """Loop closure: intermediate keyframes (new places, then map places seen again) join the map,
    the test continues the same traversal back onto mapped places; odd turns, a backward step and a
    standstill on the way."""
    rng = np.random.default_rng(seed)
    places = [_drawn(3000 * seed + k, (48, 64)) for k in range(n_map)]
    inter = [_drawn(3500 * seed + k, (48, 64)) for k in range(n_inter // 2)]
    inter += [_seen_again(places[k], rng, 5.0 + 10 * rng.random(), int(rng.integers(-2, 3)))
              for k in range(n_inter - len(inter))]
    test = [_seen_again((places + inter)[int(rng.integers(0, n_map + n_inter))], rng, 3.0 + 20 * rng.random(),
                        int(rng.integers(-3, 4))) for _ in range(n_test)]
    odo = _odometry(n_map + n_inter + n_test, rng, turn_every=5, turn=1.1, noise=0.05, starts=(0, n_map))
    odo[n_map + 2] = (-0.6, 0.1, 0.05)   # a step backwards
    odo[n_map + n_inter + 1] = 0.0       # standing still
    return _case(places + inter + test, n_map, n_inter, odo)


def blank(n_map: int = 8, n_test: int = 4) -> CaseView:
    """Identical images: every error is exactly 0, on the boundary of the strictest threshold τ = 0."""
    img = np.full((32, 64, 3), 90, np.uint8)
    rng = np.random.default_rng(5)
    return _case([img] * (n_map + n_test), n_map, 0, _odometry(n_map + n_test, rng, starts=(0, n_map)))


CASES = {
    "loop-0": lambda: loop_revisit(0),
    "loop-1": lambda: loop_revisit(1, 20, 8),
    "graded-0": lambda: graded(0),
    "graded-1": lambda: graded(1, 30, 10),
    "loop-variant-0": lambda: loop_variant(0),
    "loop-variant-1": lambda: loop_variant(1, 14, 12, 6),
    "blank": blank,
}


def _assert_same(new: MapperOutput, old: MapperOutput) -> None:
    np.testing.assert_array_equal(new.pred, old.pred)
    np.testing.assert_array_equal(new.per_frame, old.per_frame)
    assert new.pred.dtype == old.pred.dtype and new.per_frame.dtype == old.per_frame.dtype
    assert len(new.graphs) == len(old.graphs)
    for (n_nodes, n_edges), (o_nodes, o_edges) in zip(new.graphs, old.graphs):
        np.testing.assert_array_equal(n_nodes, o_nodes)
        np.testing.assert_array_equal(n_edges, o_edges)
        assert n_edges.dtype == o_edges.dtype and n_edges.shape == o_edges.shape


def _oracle(view: CaseView, taus: np.ndarray) -> MapperOutput:
    _ORACLE_MAP_PHASE.clear()
    return OracleRatSLAM().run(view, taus)


TAUS = default_taus(fast.RatSLAM())  # the full grid: 101 thresholds over [−0.2, 0]
EXAMPLE_SPLIT = Path(__file__).resolve().parents[1] / "data" / "example-split"


@pytest.mark.parametrize("name", sorted(CASES))
def test_same_answers_as_the_oracle_over_the_whole_grid(name):
    assert len(TAUS) == 101
    view = CASES[name]()
    fast._MAP_PHASE.clear()
    fast._TEMPLATES.clear()
    old = _oracle(view, TAUS)
    _assert_same(fast.RatSLAM().run(view, TAUS), old)
    _assert_same(fast.RatSLAM().run(view, TAUS), old)  # again, from the memoised map phase and templates


def test_the_cases_exercise_many_splits_and_both_outcomes():
    # The graphs of thresholds that stayed in one group are one object: count the groups at the end.
    groups = {n: len({id(g) for g in _oracle(CASES[n](), TAUS).graphs}) for n in ("graded-0", "graded-1",
                                                                                     "loop-variant-0")}
    assert min(groups.values()) >= 10, groups
    answers = _oracle(CASES["loop-variant-0"](), TAUS).pred
    assert (answers >= 0).any() and (answers == -1).any()


def test_memoised_map_phase_is_not_changed_by_later_cases():
    # Three cases on one map (same images and odometry), different tests: the fast mapper computes the
    # map phase once; each case, and the first again after the others, answers as the oracle alone.
    rng = np.random.default_rng(11)
    n_map = 20
    places = [_drawn(7000 + k) for k in range(n_map)]
    odo_map = _odometry(n_map, rng, turn_every=4, turn=np.pi / 2, noise=0.03)
    views = []
    for c in range(3):
        r = np.random.default_rng(100 + c)
        n_inter = 4 * c
        inter = [_seen_again(places[int(r.integers(0, n_map))], r, 12.0) for _ in range(n_inter)]
        test = [_seen_again(places[int(r.integers(0, n_map))], r, 3.0 + 15 * r.random(), int(r.integers(-2, 3)))
                for _ in range(7)]
        odo = np.concatenate([odo_map, _odometry(n_inter + 7, r, turn_every=3, turn=0.5, starts=(0,))])
        views.append(_case(places + inter + test, n_map, n_inter, odo))
    assert len({v.map_key() for v in views}) == 1
    expected = [_oracle(v, TAUS) for v in views]
    fast._MAP_PHASE.clear()
    mapper = fast.RatSLAM()
    for v, old in zip(views + views[:1], expected + expected[:1]):
        _assert_same(mapper.run(v, TAUS), old)
    assert len(fast._MAP_PHASE) == 1


def test_template_cache_is_bounded(monkeypatch):
    monkeypatch.setattr(fast, "_TEMPLATE_LIMIT", 5)
    fast._TEMPLATES.clear()
    view = loop_revisit(3, 8, 3)
    fast._MAP_PHASE.clear()
    _assert_same(fast.RatSLAM().run(view, TAUS), _oracle(view, TAUS))
    assert len(fast._TEMPLATES) == 5


def test_same_answers_on_rendered_cases():
    # The shipped example split: rendered corridor images, noisy odometry, loop and kidnapped cases on
    # one map (the fast mapper reuses its map phase from the second case on).
    from topobench_sim.io.split_view import SplitData

    data = SplitData(EXAMPLE_SPLIT)
    views = [data.view(c) for c in data.split.cases[:4]]
    assert {v.n_inter > 0 for v in views} == {True, False}
    fast._MAP_PHASE.clear()
    _ORACLE_MAP_PHASE.clear()
    oracle, mapper = OracleRatSLAM(), fast.RatSLAM()
    for v in views:
        _assert_same(mapper.run(v, TAUS), oracle.run(v, TAUS))
