"""RatSLAM: local view cells, a pose-cell attractor network driven by odometry, and an experience map.

The swept threshold is the view-template match error. A different threshold changes everything
that follows, so the τ grid is answered in one pass by carrying one state per group of thresholds
that have behaved identically so far, and splitting a group when a match decision divides it.
Parameters: shared/reference/baselines.md (OpenRatSLAM), pose cells sized for small spaces.
"""

from __future__ import annotations

import copy
import math
from dataclasses import dataclass, field

import numpy as np
from scipy.ndimage import gaussian_filter

from topobench_sim.mappers.base import CaseView, MapperOutput
from topobench_sim.vpr.classical import RatSLAMTemplate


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


@dataclass(frozen=True)
class RatSLAM:
    """RatSLAM with its template-match threshold swept over `score_range`."""

    size_xy: int = 11
    size_th: int = 36
    cell_m: float = 0.5
    shift: int = 5
    inject: float = 0.15
    global_inhibition: float = 2e-5
    exp_threshold: float = 2.0
    name: str = "ratslam"
    score_range: tuple[float, float] = (0.0, 0.2)
    _memo: dict = field(default_factory=dict, compare=False, repr=False)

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
            match = taus[idx] >= err[j] if j >= 0 else np.zeros(len(idx), bool)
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
        key = (view.case.map.traversal, view.case.map.frames, taus.tobytes())
        if key not in self._memo:
            groups = [(np.arange(len(taus)), self._fresh())]
            for k in range(view.n_map):
                groups = self._step(groups, taus, self._template(view.image(k)), view.odometry[k], k)
            self._memo.clear()  # keep one map's state: cases of a split share few maps, in order
            self._memo[key] = groups
        groups = [(idx, copy.deepcopy(st)) for idx, st in self._memo[key]]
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
