"""`topobench inspect`: one Rerun recording of a case (or of every failure of a run) — the map and the
mapper's graph, the test path, the current test image beside the predicted, true and distractor
keyframes, the similarity against τ along the test sequence, and the decision at each step."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from topobench_sim.errors import InputError
from topobench_sim.extras import require
from topobench_sim.io.streams import read_graphs
from topobench_sim.mappers import available
from topobench_sim.running import MapperSpec, fitted_mapper, split_datas
from topobench_sim.io.split_view import SplitData
from topobench_sim.io.results import load_predictions, read_results
from topobench_sim.mappers import chain_graph_for, default_taus
from topobench_sim.records import CASE_TYPES, Case
from topobench_sim.scoring.success import prediction_success

APP_ID = "topobench-sim"


@dataclass(frozen=True)
class Decision:
    """A mapper's run on one case at one threshold, with what the viewer shows."""

    case: Case
    mapper: str
    tau: float
    per_frame: np.ndarray
    nodes: np.ndarray
    edges: np.ndarray
    success: bool


EXTERNAL = ("predictions", "stream", "object")  # a mapper's `params` key when the run cannot re-run it


def _decision(run: Path, name: str, doc: dict, data: SplitData, case: Case, tau: float, grid: int) -> Decision:
    """A registered mapper is re-run (for its own graph); any other — an object from the Python API, a
    score stream, a predictions file — is shown from the decisions the run stored."""
    params = doc.get("params", {})
    if not any(k in params for k in EXTERNAL) and name in available():
        return _run(data, case, MapperSpec(name, params), tau, grid)
    preds = load_predictions(run, name)
    i = preds.case_ids.index(case.id)
    ti = int(np.argmin(np.abs(preds.taus - tau)))
    n_test = len(case.test.frames)
    if preds.per_frame is not None:
        per_frame = preds.per_frame[i, ti, :n_test]
    else:  # per-τ predictions: only the final decision is known
        per_frame = np.r_[np.full(n_test - 1, -1), preds.pred[i, ti]]
    graph = None
    if "graphs" in params:
        cases = list(data.split.cases)
        graph = read_graphs(Path(params["graphs"]), cases)[cases.index(case)]
    nodes, edges = graph if graph is not None else chain_graph_for(len(case.map.frames), len(case.intermediate.frames),
                                                                   per_frame)
    return Decision(case, name, float(preds.taus[ti]), per_frame, np.asarray(nodes), np.asarray(edges),
                    prediction_success(int(preds.pred[i, ti]), case, data.split.params.d))


def _run(data: SplitData, case: Case, spec: MapperSpec, tau: float, grid: int) -> Decision:
    mapper = fitted_mapper(spec, data)
    taus = default_taus(mapper, grid)
    view = data.view(case)
    out = mapper.run(view, taus)
    ti = int(np.argmin(np.abs(taus - tau)))
    nodes, edges = out.graphs[ti] if out.graphs is not None and out.graphs[ti] is not None else \
        chain_graph_for(view.n_map, view.n_inter, out.per_frame[ti])
    pred = int(out.pred[ti])
    return Decision(case, spec.name, float(taus[ti]), out.per_frame[ti], np.asarray(nodes), np.asarray(edges),
                    prediction_success(pred, case, data.split.params.d))


def blueprint():
    """Metric map and graph on the left; the four images, the similarity plot and the decisions on the right."""
    import rerun.blueprint as rrb

    return rrb.Blueprint(
        rrb.Horizontal(
            rrb.Vertical(rrb.Spatial3DView(origin="/", contents=["world/**"], name="map and test path"),
                         rrb.GraphView(origin="graph", name="mapper's graph"), row_shares=[3, 2]),
            rrb.Vertical(
                rrb.Grid(rrb.Spatial2DView(origin="images/test", name="test keyframe"),
                         rrb.Spatial2DView(origin="images/predicted", name="predicted"),
                         rrb.Spatial2DView(origin="images/true", name="true place"),
                         rrb.Spatial2DView(origin="images/distractor", name="best distractor")),
                rrb.TimeSeriesView(origin="similarity", name="similarity vs τ"),
                rrb.Horizontal(rrb.TextDocumentView(origin="case", name="case"),
                               rrb.TextLogView(origin="decisions", name="decisions")),
                row_shares=[3, 2, 2]),
            column_shares=[2, 3]),
        collapse_panels=True)


def _image(img: np.ndarray):
    import rerun as rr

    return rr.Image(img).compress(jpeg_quality=90)


def _log_case(rec, data: SplitData, d: Decision, frame0: int, case_index: int | None) -> int:
    """Log one case from frame `frame0` on: what holds for the whole case, then each test step."""
    case = d.case
    view = data.view(case)
    xy = data.geometry(case)[0][:, :2]
    n, i_ = view.n_map, view.n_inter
    colours = np.array([[70, 130, 220]] * n + [[60, 200, 200]] * i_ + [[230, 120, 40]] * view.n_test, np.uint8)
    _log_scene(rec, case, view, d, xy, colours, frame0, case_index)
    for t in range(view.n_test):
        _log_step(rec, case, view, d, xy, t, frame0 + t, case_index)
    return frame0 + view.n_test


def _log_scene(rec, case: Case, view, d: Decision, xy: np.ndarray, colours: np.ndarray, frame0: int,
               case_index: int | None) -> None:
    """The map and test paths, the true place, the mapper's graph, the case's text and fixed images."""
    import rerun as rr

    n, i_ = view.n_map, view.n_inter
    z = np.zeros((len(xy), 1))
    rec.set_time("frame", sequence=frame0)
    if case_index is not None:
        rec.set_time("case", sequence=case_index)
    rec.log("world/keyframes", rr.Points3D(np.hstack([xy, z])[: n + i_], colors=colours[: n + i_], radii=0.06,
                                          labels=[str(k) for k in range(n + i_)]))
    rec.log("world/map_path", rr.LineStrips3D([np.hstack([xy[:n], z[:n]])], colors=[[70, 130, 220]], radii=0.02))
    rec.log("world/test_path", rr.LineStrips3D([np.hstack([xy[n + i_:], z[n + i_:] + 0.02])], colors=[[230, 120, 40]],
                                               radii=0.03))
    gt_last = list(case.gt[-1])
    if gt_last:
        rec.log("world/true_place", rr.Points3D(np.hstack([xy[gt_last], z[gt_last] + 0.05]), colors=[[40, 200, 60]],
                                                radii=0.15))
    else:
        rec.log("world/true_place", rr.Clear(recursive=False))
    ids = [f"n{k}" for k in d.nodes]
    rec.log("graph", rr.GraphNodes(node_ids=ids, positions=xy[d.nodes] * [1, -1] * 40, labels=[str(k) for k in d.nodes],
                                   colors=colours[np.minimum(d.nodes, len(colours) - 1)]))
    rec.log("graph", rr.GraphEdges(edges=[(f"n{a}", f"n{b}") for a, b in d.edges], graph_type="undirected"))
    truth = f"true: {gt_last}" if gt_last else "novel place (correct answer: −1)"
    rec.log("case", rr.TextDocument(
        f"# {case.id}\n\n**{case.type}**, {case.variant}, env {case.env}\n\n"
        f"S⁺ = {case.s_plus}, S⁻ = {case.s_minus}, r = {case.ratio}, distractor = {case.distractor}\n\n"
        f"{_factor_line(case)}"
        f"**{d.mapper}** at τ = {d.tau:.3g}: answer {int(d.per_frame[-1])} → {'SUCCESS' if d.success else 'FAILURE'} "
        f"({truth})", media_type="text/markdown"))
    if case.distractor is not None:
        rec.log("images/distractor", _image(view.image(case.distractor)))
    rec.log("images/true", _image(view.image(gt_last[0])) if gt_last else rr.Clear(recursive=False))


def _factor_line(case: Case) -> str:
    """The case's difficulty factors as one Markdown paragraph (none for a schema-2 case)."""
    f = case.factors
    if f is None:
        return ""
    gap = "none" if f.viewpoint_gap is None else f"{f.viewpoint_gap.lateral_m:.2f} m, {f.viewpoint_gap.yaw_deg:.1f}°"
    spacing = "—" if f.spacing_ratio is None else f"{f.spacing_ratio:.2f}"
    return (f"aliased extent {f.aliased_extent}, viewpoint gap {gap}, spacing ratio {spacing}, "
            f"{' → '.join(f.condition_pair)}\n\n")


def _log_step(rec, case: Case, view, d: Decision, xy: np.ndarray, t: int, frame: int, case_index: int | None) -> None:
    """Test step t: the image, the robot, the similarity against τ, the localization and the decision."""
    import rerun as rr

    sim = view.test_sim
    rec.set_time("frame", sequence=frame)
    if case_index is not None:
        rec.set_time("case", sequence=case_index)
    k = view.n_map + view.n_inter + t
    rec.log("images/test", _image(view.image(k)))
    rec.log("world/robot", rr.Points3D([[xy[k, 0], xy[k, 1], 0.1]], colors=[[230, 60, 40]], radii=0.2))
    best = int(np.argmax(sim[t]))
    rec.log("similarity/best", rr.Scalars(float(sim[t, best])))
    rec.log("similarity/tau", rr.Scalars(d.tau))
    if case.gt[t]:
        rec.log("similarity/true", rr.Scalars(float(sim[t, list(case.gt[t])].max())))
    loc = int(d.per_frame[t])
    if loc >= 0:
        rec.log("images/predicted", _image(view.image(loc)))
        rec.log("world/predicted", rr.Points3D([[xy[loc, 0], xy[loc, 1], 0.1]], colors=[[220, 40, 200]], radii=0.2))
    else:
        rec.log("images/predicted", rr.Clear(recursive=False))
        rec.log("world/predicted", rr.Clear(recursive=False))
    ok = "true place" if loc in case.gt[t] else ("—" if loc < 0 else "elsewhere")
    rec.log("decisions", rr.TextLog(f"[{case.id}] step {t}: best node {best} (sim {sim[t, best]:.3f}); "
                                    f"localized at {loc} ({ok})", level="INFO" if loc < 0 or ok == "true place" else "WARN"))


def _setup(run: Path, mapper: str | None):
    res = read_results(run)
    name = mapper or next(iter(res.mappers))
    if name not in res.mappers:
        raise InputError(run, f"mapper {name!r} is not in this run", f"the run has {', '.join(res.mappers)}")
    splits = split_datas([Path(p) for p in res.params["splits"]], res.params["model"], progress=False)
    return res, name, res.mappers[name], splits


def _tau(doc: dict, op: str, tau: float | None, run: Path) -> float:
    if tau is not None:
        return tau
    point = doc["operating_points"].get(op)
    if point is None or point.get("tau") is None:
        raise InputError(run, f"operating point {op!r} is undefined for this mapper", "pass --tau")
    return float(point["tau"])


def inspect_case(run: Path, case_id: str, out: Path | None, *, mapper: str | None = None, op: str = "bla_max",
                 tau: float | None = None, spawn: bool = False) -> Path | None:
    """Write (or show) one case's recording."""
    require("viz", "topobench inspect")
    import rerun as rr

    res, name, doc, splits = _setup(run, mapper)
    for data in splits:
        case = next((c for c in data.split.cases if c.id == case_id), None)
        if case is not None:
            break
    else:
        raise InputError(case_id, "no such case in the run's splits", "case ids are in cases.jsonl")
    d = _decision(run, name, doc, data, case, _tau(doc, op, tau, run), int(res.params.get("grid") or 101))
    rec = rr.RecordingStream(APP_ID, recording_id=f"{case.id}-{name}")
    target = _target(rec, out, spawn)
    rec.send_blueprint(blueprint())
    _log_case(rec, data, d, 0, None)
    rec.flush()
    return target


def _target(rec, out: Path | None, spawn: bool) -> Path | None:
    if spawn:
        rec.spawn()
        return None
    if out is None:
        raise InputError("inspect", "nowhere to write", "pass --out FILE.rrd or --spawn")
    Path(out).parent.mkdir(parents=True, exist_ok=True)
    rec.save(str(out))
    return Path(out)


def inspect_failures(run: Path, out: Path | None, *, mapper: str | None = None, op: str = "bla_max",
                     tau: float | None = None, spawn: bool = False, limit: int | None = None) -> tuple[Path | None, int]:
    """Every failed test case of a mapper at an operating point in one recording, grouped by type."""
    require("viz", "topobench inspect")
    import rerun as rr

    res, name, doc, splits = _setup(run, mapper)
    t = _tau(doc, op, tau, run)
    grid = int(res.params.get("grid") or 101)
    pred = load_predictions(run, name).at(t)
    failures = []
    for data in splits:
        for c in data.split.cases:
            if c.role == "test" and not prediction_success(int(pred[c.id]), c, data.split.params.d):
                failures.append((CASE_TYPES.index(c.type), c.id, data, c))
    failures.sort(key=lambda f: (f[0], f[1]))
    if limit is not None:
        failures = failures[:limit]
    rec = rr.RecordingStream(APP_ID, recording_id=f"failures-{name}-{op}")
    target = _target(rec, out, spawn)
    rec.send_blueprint(blueprint())
    frame = 0
    for idx, (_, _, data, case) in enumerate(failures):
        frame = _log_case(rec, data, _decision(run, name, doc, data, case, t, grid), frame, idx)
    rec.flush()
    return target, len(failures)


_STAMPED = {"log_time", "log_tick"}  # what Rerun stamps on every row from the wall clock and its own counter


def recording_digest(path: Path) -> str:
    """sha256 of what a recording logs — entity, our timelines' values, every component value —
    leaving out what Rerun adds itself (row ids, wall-clock log times, recording properties, chunk
    boundaries), so two recordings of the same run compare equal although their bytes differ."""
    import hashlib

    from rerun.chunk import RrdReader

    rows: list[str] = []
    for chunk in RrdReader(str(path)).stream():
        entity = str(chunk.entity_path)
        if entity.startswith("/__properties"):
            continue
        batch = chunk.to_record_batch()
        cols = [n for n in batch.schema.names if n not in _STAMPED and not n.startswith("rerun.controls.")]
        timelines = [n for n in cols if n in chunk.timeline_names]
        values = {n: batch.column(n).to_pylist() for n in cols}
        for i in range(batch.num_rows):
            when = tuple(values[t][i] for t in timelines)
            for n in cols:
                if n not in timelines and values[n][i] is not None:
                    digest = hashlib.sha256(repr(values[n][i]).encode()).hexdigest()
                    rows.append(f"{entity} {timelines}={when} {n} {digest}")
    return hashlib.sha256("\n".join(sorted(rows)).encode()).hexdigest()
