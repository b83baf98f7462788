"""RatSLAM: local view cells, a pose-cell attractor network driven by odometry, and an experience map.

The swept score is the negated view-template match error (DESIGN §3: a larger τ never accepts more):
a template matches when −error ≥ τ, i.e. error ≤ −τ. A different threshold changes everything
that follows, so the τ grid is answered in one pass by carrying one state per group of thresholds
that have behaved identically so far, and splitting a group when a match decision divides it.
Parameters: shared/reference/baselines.md (OpenRatSLAM), pose cells sized for small spaces.

How it is made fast (the same answers as the per-group loop it replaced, bit for bit; tested against
a verbatim copy of that loop in tests/mappers/test_ratslam_equivalence.py):

- Every group's templates are views of earlier stream keyframes (a group stores the current
  keyframe's view when it does not match), so one keyframe's errors against *all* earlier keyframes'
  templates (a preallocated array) serve every group: a group's best match is the argmin over the
  templates it holds (a mask), in the order it stored them.
- The groups' states live in arrays with one row per group (pose cells (G, θ, y, x), template
  masks and cells, experiences, the active experience after each keyframe): path integration, the
  attractor's Gaussian filters, peaks and the experience lookup are one numpy call for all groups,
  and a split copies rows. Path integration transforms only the (group, θ) layers with activity
  (about half), with scipy.fft's pocketfft in numpy's axis order and per-pass scaling.
- Each batched call computes every element with the operations, and in the order, of the
  per-group form (numpy and scipy transform, filter and reduce each line or row alone), which is
  why the answers are identical rather than close: no float feeding a comparison (template errors
  against τ, argmax of the pose cells, cell distances) changes by a bit.
- The map phase is computed once per map (a small bounded memo, copied on reuse, never mutated),
  and each image's template is cached by its content digest.
- The experience map's links are the changes of the active experience; their relaxation
  (OpenRatSLAM moves experiences towards their odometric offsets) is not computed, because no
  decision and nothing reported (nodes and edges) reads an experience's position.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy import fft as sp_fft
from scipy.ndimage import gaussian_filter

from topobench_sim.mappers.base import CaseView, MapperOutput
from topobench_sim.vpr.classical import RatSLAMTemplate

_MAP_LIMIT = 4           # maps whose map phase is kept (about 5 MB each on the 101-threshold grid)
_TEMPLATE_LIMIT = 20_000  # images whose template is kept (2.4 kB each)
_MAP_PHASE: dict[tuple, tuple[_Groups, np.ndarray]] = {}  # (mapper, map key, τ grid) → (groups, map templates)
_TEMPLATES: dict[str, np.ndarray] = {}                     # image sha256 → raw 10×60 template (float32)
_VIEW = RatSLAMTemplate()


def _remember(cache: dict, key, value, limit: int):
    """Store `value` under `key`, dropping the oldest entries beyond `limit`; returns `value`."""
    cache[key] = value
    while len(cache) > limit:
        cache.pop(next(iter(cache)))
    return value


@dataclass
class _Groups:
    """One state per group of thresholds, the groups along axis 0 of every array (`n` in use, room
    for one per threshold); S keyframe slots along axis 1 (stream index = slot)."""

    n: int
    member: np.ndarray      # (T,) the group of each threshold
    cells: np.ndarray       # (T, θ, y, x) pose-cell activity, each group's sums to 1
    has_tmpl: np.ndarray    # (T, S) bool: the group holds keyframe k's view as a template
    tmpl_cell: np.ndarray   # (T, S, 3) the cell (θ, y, x) the template was stored at
    exp_cell: np.ndarray    # (T, S, 3) experience e's cell (x, y, θ)
    exp_tmpl: np.ndarray    # (T, S) its template (the keyframe whose view it is)
    exp_origin: np.ndarray  # (T, S) the stream index of the keyframe that created it
    n_exp: np.ndarray       # (T,) experiences so far
    active: np.ndarray      # (T, S) the active experience after keyframe k

    @classmethod
    def fresh(cls, n_taus: int, slots: int, shape: tuple[int, int, int]) -> _Groups:
        """One group holding every threshold, activity at the centre cell of heading 0."""
        cells = np.zeros((n_taus, *shape))
        cells[0, 0, shape[1] // 2, shape[2] // 2] = 1.0
        z = np.zeros((n_taus, slots), np.int64)
        return cls(1, np.zeros(n_taus, np.int64), cells, np.zeros((n_taus, slots), bool),
                   np.zeros((n_taus, slots, 3), np.int64), np.zeros((n_taus, slots, 3), np.int64), z.copy(),
                   z.copy(), np.zeros(n_taus, np.int64), np.full((n_taus, slots), -1, np.int64))

    def resized(self, slots: int) -> _Groups:
        """A copy with `slots` keyframe slots (the first min(S, slots) kept): shares no array with self."""
        def pad(a, fill=0):
            out = np.full((a.shape[0], slots, *a.shape[2:]), fill, a.dtype)
            m = min(slots, a.shape[1])
            out[:, :m] = a[:, :m]
            return out
        return _Groups(self.n, self.member.copy(), self.cells.copy(), pad(self.has_tmpl, False), pad(self.tmpl_cell),
                       pad(self.exp_cell), pad(self.exp_tmpl), pad(self.exp_origin), self.n_exp.copy(),
                       pad(self.active, -1))

    def split(self, rows: np.ndarray) -> np.ndarray:
        """Copy groups `rows` into new groups; returns the new rows."""
        new = np.arange(self.n, self.n + len(rows))
        for a in (self.cells, self.has_tmpl, self.tmpl_cell, self.exp_cell, self.exp_tmpl, self.exp_origin,
                  self.n_exp, self.active):
            a[new] = a[rows]
        self.n += len(rows)
        return new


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
        return self._centred(_VIEW.template(img))

    @staticmethod
    def _centred(raw: np.ndarray) -> np.ndarray:
        t = raw.astype(np.float64)
        return t - t.mean() + 0.5

    def _view_template(self, view: CaseView, k: int) -> np.ndarray:
        """Keyframe k's template, its raw form cached by the image's content digest."""
        key = view.image_keys[k] if len(view.image_keys) == len(view.images) else None
        raw = _TEMPLATES.get(key) if key else None
        if raw is None:
            raw = _VIEW.template(view.image(k))
            if key:
                _remember(_TEMPLATES, key, raw, _TEMPLATE_LIMIT)
        return self._centred(raw)

    def _errors(self, t: np.ndarray, stored: np.ndarray) -> np.ndarray:
        """Mean absolute difference to each stored template (K, h, w), minimised over horizontal shifts.

        One expression per shift over all stored templates, into one contiguous scratch array of the
        shape numpy's temporary had: each row is reduced alone and in the same order, so a template's
        error does not depend on which other templates are stored."""
        w = t.shape[1]
        best = np.full(len(stored), np.inf)
        scratch = np.empty(stored.size)
        for k in range(-self.shift, self.shift + 1):
            a = t[:, max(0, k): w + min(0, k)]
            b = stored[:, :, max(0, -k): w - max(0, k)]
            d = scratch[: b.size].reshape(b.shape)
            np.subtract(b, a[None], out=d)
            np.abs(d, out=d)
            np.minimum(best, d.mean(axis=(1, 2)), out=best)
        return best

    def _path_integrate(self, c: np.ndarray, dx: float, dy: float, dyaw: float) -> np.ndarray:
        """Every group's activity (G, θ, y, x) moved by one odometry step (a new array).

        Only layers (group, θ) with activity are computed; an empty layer stays empty (the per-layer
        arithmetic is that of the whole-array form: numpy transforms each line alone)."""
        G, n_th = c.shape[0], self.size_th
        layers = c.reshape(G * n_th, self.size_xy, self.size_xy)
        src_live = layers.reshape(G, n_th, -1).any(axis=2)
        # Rotation: shift along θ by dyaw in cells (linear interpolation between neighbours):
        # layer θ becomes (1 − f)·layer(θ − k) + f·layer(θ − k − 1), as with np.roll(c, k) and k + 1.
        r = dyaw / (2 * math.pi / n_th)
        k = math.floor(r)
        f = r - k
        th = np.arange(n_th)
        base = np.arange(G)[:, None] * n_th
        src_a = base + (th - k) % n_th
        src_b = base + (th - k - 1) % n_th
        if f == 0:  # (1 − 0)·x + 0·y is x (up to the sign of a zero, which nothing here can see)
            live = np.flatnonzero(np.roll(src_live, k, axis=1))
            moved = layers[src_a.ravel()[live]]
        else:
            live = np.flatnonzero(np.roll(src_live, k, axis=1) | np.roll(src_live, k + 1, axis=1))
            moved = (1 - f) * layers[src_a.ravel()[live]] + f * layers[src_b.ravel()[live]]
        # Translation: every θ layer moves along its own heading by the distance travelled, all layers
        # and groups at once as a Fourier phase shift (periodic, like the network).
        v = math.hypot(dx, dy) / self.cell_m * (1 if dx >= 0 else -1)
        if abs(v) > 1e-9:
            ang = 2 * np.pi * np.arange(self.size_th) / self.size_th
            k = np.fft.fftfreq(self.size_xy)
            phase = np.exp(-2j * np.pi * (k[None, None, :] * (v * np.cos(ang))[:, None, None]
                                          + k[None, :, None] * (v * np.sin(ang))[:, None, None]))
            # numpy's fft2 / ifft2 (axes (1, 2)): the x axis, then y; the inverse scaled by 1/n in each pass.
            # scipy.fft runs the same pocketfft transforms, faster over two axes at once.
            spec = sp_fft.fft2(moved.astype(np.complex128), axes=(2, 1), overwrite_x=True)
            spec *= phase[live % n_th]
            back = sp_fft.ifft(sp_fft.ifft(spec, axis=2, overwrite_x=True), axis=1, overwrite_x=True)
            moved = np.maximum(back.real, 0.0)
        out = np.zeros_like(layers)
        out[live] = moved
        return out.reshape(c.shape)

    def _attractor(self, c: np.ndarray) -> np.ndarray:
        """Excitation, inhibition, global inhibition and normalisation of every group (G, θ, y, x)
        (the operations of the per-group form, in its order; in place where that changes nothing)."""
        ax = (1, 2, 3)
        c = gaussian_filter(c, sigma=1.0, mode="wrap", truncate=3.0, axes=ax)                   # 7³ excitation
        inhibit = gaussian_filter(c, sigma=math.sqrt(2.0), mode="wrap", truncate=1.5, axes=ax)  # 5³ inhibition
        inhibit *= 0.5
        c -= inhibit
        c -= self.global_inhibition
        np.maximum(c, 0.0, out=c)
        total = c.reshape(len(c), -1).sum(axis=1)
        dead = ~(total > 0)
        c /= np.where(dead, 1.0, total)[:, None, None, None]
        if dead.any():  # all activity inhibited away: start again from one cell
            c[dead] = 0.0
            c[dead, 0, self.size_xy // 2, self.size_xy // 2] = 1.0
        return c

    def _peaks(self, c: np.ndarray) -> np.ndarray:
        """(G, 3) the (θ, y, x) of each group's most active cell (first in C order on ties)."""
        flat = np.argmax(c.reshape(len(c), -1), axis=1)
        return np.stack(np.unravel_index(flat, c.shape[1:]), axis=1)

    def _distance_table(self) -> np.ndarray:
        """Pose-cell distance by wrapped |Δx|, |Δy|, |Δθ| (each ≤ half the ring), in cells of x."""
        hx, ht = self.size_xy // 2 + 1, self.size_th // 2 + 1
        return np.array([[[math.sqrt(a ** 2 + b ** 2 + (t * self.size_xy / self.size_th) ** 2) for t in range(ht)]
                          for b in range(hx)] for a in range(hx)])

    # -- one pass over the τ grid ---------------------------------------------------------------------
    def _match(self, g: _Groups, taus: np.ndarray, T: np.ndarray, k: int) -> tuple[np.ndarray, np.ndarray]:
        """Per group the best earlier template of its own (j), and per threshold whether it matched."""
        G = g.n
        if not k:
            return np.zeros(G, np.int64), np.zeros(len(taus), bool)
        err = self._errors(T[k], T[:k])
        held = g.has_tmpl[:G, :k]
        masked = np.where(held, err[None, :], np.inf)
        j = np.argmin(masked, axis=1)
        has = held[np.arange(G), j]
        best = masked[np.arange(G), j]
        return j, has[g.member] & (-best[g.member] >= taus)

    def _step(self, g: _Groups, taus: np.ndarray, T: np.ndarray, k: int, odo: np.ndarray,
              dist_table: np.ndarray) -> None:
        """Keyframe k (template T[k], odometry `odo`) for every group; splits groups in place."""
        G = g.n
        c = self._path_integrate(g.cells[:G], *odo)
        j, match = self._match(g, taus, T, k)
        some = np.zeros(G, bool)
        some[g.member[match]] = True
        other = np.zeros(G, bool)
        other[g.member[~match]] = True
        matched = some.copy()
        divided = np.flatnonzero(some & other)
        if len(divided):  # the thresholds that did not match go on as a copy of their group
            g.cells[:G] = c
            new = g.split(divided)
            slot = np.full(G, -1, np.int64)
            slot[divided] = new
            moved = ~match & (slot[g.member] >= 0)
            g.member[moved] = slot[g.member[moved]]
            G = g.n
            c = g.cells[:G].copy()
            j = np.concatenate([j, j[divided]])
            matched = np.concatenate([matched, np.zeros(len(new), bool)])
        rows = np.arange(G)
        mi, ui = rows[matched], rows[~matched]
        # A matched template injects energy at its cell; otherwise the view is stored at the current peak.
        cell = g.tmpl_cell[mi, j[mi]]
        c[mi, cell[:, 0], cell[:, 1], cell[:, 2]] += self.inject
        if len(ui):
            g.has_tmpl[ui, k] = True
            g.tmpl_cell[ui, k] = self._peaks(c[ui])
        c = self._attractor(c)
        g.cells[:G] = c
        self._experience(g, matched, j, self._peaks(c)[:, ::-1], k, dist_table)

    def _experience(self, g: _Groups, matched: np.ndarray, j: np.ndarray, peak: np.ndarray, k: int,
                    dist_table: np.ndarray) -> None:
        """Per group: a matched template's closest experience within the threshold (last on ties), else a
        new experience at the pose-cell peak (x, y, θ); the active experience after keyframe k."""
        G = g.n
        rows = np.arange(G)
        mi = rows[matched]
        tmpl = np.where(matched, j, k)
        found = np.full(G, -1, np.int64)
        if len(mi) and g.n_exp[mi].max() > 0:
            E = int(g.n_exp[mi].max())
            d = np.abs(g.exp_cell[mi, :E] - peak[mi, None, :])
            ring = np.array([self.size_xy, self.size_xy, self.size_th])
            d = np.minimum(d % ring, ring - d % ring)
            dist = dist_table[d[..., 0], d[..., 1], d[..., 2]]
            ok = ((np.arange(E)[None, :] < g.n_exp[mi, None]) & (g.exp_tmpl[mi, :E] == j[mi, None])
                  & (dist <= self.exp_threshold))
            dist = np.where(ok, dist, np.inf)
            near = ok & (dist == dist.min(axis=1, keepdims=True))
            last = E - 1 - np.argmax(near[:, ::-1], axis=1)
            found[mi] = np.where(near.any(axis=1), last, -1)
        new = rows[found < 0]
        e = g.n_exp[new]
        g.exp_cell[new, e] = peak[new]
        g.exp_tmpl[new, e] = tmpl[new]
        g.exp_origin[new, e] = k
        g.n_exp[new] += 1
        found[new] = e
        g.active[:G, k] = found

    def _map_phase(self, view: CaseView, taus: np.ndarray) -> tuple[_Groups, np.ndarray]:
        key = (self, view.map_key(), taus.tobytes())
        if key not in _MAP_PHASE:
            n = view.n_map
            T = np.zeros((n, _VIEW.height, _VIEW.width))
            g = _Groups.fresh(len(taus), n, (self.size_th, self.size_xy, self.size_xy))
            table = self._distance_table()
            for k in range(n):
                T[k] = self._view_template(view, k)
                self._step(g, taus, T, k, view.odometry[k], table)
            # What the map phase depends on is the key; later cases get copies (resized), never these arrays.
            _remember(_MAP_PHASE, key, (g, T), _MAP_LIMIT)
        return _MAP_PHASE[key]

    def run(self, view: CaseView, taus: np.ndarray) -> MapperOutput:  # noqa: D102
        taus = np.asarray(taus, float)
        n_prior, total = view.n_prior, view.n_map + view.n_inter + view.n_test
        memo, T_map = self._map_phase(view, taus)
        g = memo.resized(total)
        T = np.zeros((total, _VIEW.height, _VIEW.width))
        T[: view.n_map] = T_map
        table = self._distance_table()
        per_frame = np.full((len(taus), view.n_test), -1, dtype=np.int64)
        for k in range(view.n_map, total):
            T[k] = self._view_template(view, k)
            self._step(g, taus, T, k, view.odometry[k], table)
            t = k - n_prior
            if t >= 0:
                origin = g.exp_origin[np.arange(g.n), g.active[: g.n, k]]
                per_frame[:, t] = np.where(origin < n_prior, origin, -1)[g.member]
        graphs: list = [None] * len(taus)
        for r in range(g.n):
            nodes = g.exp_origin[r, : g.n_exp[r]].copy()
            act = g.active[r]
            change = act[1:] != act[:-1]
            edges = np.stack([act[:-1][change], act[1:][change]], axis=1).astype(np.int64).reshape(-1, 2)
            for i in np.flatnonzero(g.member == r):
                graphs[i] = (nodes, edges)
        return MapperOutput(per_frame[:, -1], per_frame, graphs)
