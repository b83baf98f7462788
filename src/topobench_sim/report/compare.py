"""`topobench report`: several runs side by side — one Table II, one set of curves, and an HTML page
with both and a strip of the worst failures (test image, what the mapper chose, the true place)."""

from __future__ import annotations

import html
from pathlib import Path
from typing import Sequence

import cv2
import numpy as np

from topobench_sim.io.results import load_predictions, read_results
from topobench_sim.report.page import inline_png, markdown_html
from topobench_sim.scoring.success import prediction_success


def merged_mappers(runs: Sequence[Path]) -> dict[str, dict]:
    """Every mapper of every run, named `mapper` (one run) or `mapper@run` (several)."""
    out = {}
    for run in runs:
        res = read_results(run)
        for name, doc in res.mappers.items():
            out[name if len(runs) == 1 else f"{name}@{Path(run).name}"] = doc
    return out


def summaries_from_docs(docs: dict[str, dict]) -> dict:
    """The score summaries (for the curves) of results.json mapper documents."""
    from topobench_sim.scoring.summary import ScoreSummary

    return {name: ScoreSummary.from_json(doc) for name, doc in docs.items()}


def _thumb(path: Path, width: int = 160) -> np.ndarray:
    img = cv2.imread(str(path))
    if img is None:
        return np.zeros((width * 3 // 4, width, 3), np.uint8)
    return cv2.resize(img, (width, int(round(img.shape[0] * width / img.shape[1]))), interpolation=cv2.INTER_AREA)


def worst_failures(run: Path, mapper: str, n: int = 6, op: str = "bla_max") -> list[dict]:
    """Failed test cases ranked by how wrong they were: a false accept of a novel place by its
    similarity, a wrong revisit by the route distance of the chosen node from the truth."""
    from topobench_sim.running import split_datas

    res = read_results(run)
    tau = res.mappers[mapper]["operating_points"][op]["tau"]
    if tau is None:
        return []
    pred = load_predictions(run, mapper).at(tau)
    found = []
    for data in split_datas([Path(p) for p in res.params["splits"]], res.params["model"], progress=False):
        for c in data.split.cases:
            p = int(pred[c.id])
            if c.role != "test" or prediction_success(p, c, data.split.params.d):
                continue
            view, paths = data.view(c), data.image_paths(c)
            if c.is_revisit:
                badness = 1e3 if p < 0 else float(c.route_to_gt[p])
            else:
                badness = float(view.test_sim[-1, p])
            found.append({"case": c.id, "type": c.type, "pred": p, "badness": badness,
                          "test": paths[-1], "chosen": paths[p] if p >= 0 else None,
                          "true": paths[c.gt[-1][0]] if c.gt[-1] else None})
    found.sort(key=lambda f: -f["badness"])
    return found[:n]


def failure_strip(fails: list[dict], path: Path) -> Path | None:
    """A PNG: per failure a row of test image | chosen keyframe | true keyframe, labelled."""
    if not fails:
        return None
    rows = []
    for f in fails:
        tiles = []
        for key, label in (("test", "test"), ("chosen", f"chose {f['pred']}"), ("true", "true place")):
            t = _thumb(f[key]) if f[key] is not None else np.full((120, 160, 3), 40, np.uint8)
            if f[key] is None:
                cv2.putText(t, "new place" if key == "chosen" else "(novel)", (30, 64), cv2.FONT_HERSHEY_SIMPLEX, 0.5,
                            (220, 220, 220), 1, cv2.LINE_AA)
            cv2.rectangle(t, (0, 0), (t.shape[1], 14), (0, 0, 0), -1)
            cv2.putText(t, f"{label}", (3, 11), cv2.FONT_HERSHEY_SIMPLEX, 0.35, (255, 255, 255), 1, cv2.LINE_AA)
            tiles.append(t)
        h = min(t.shape[0] for t in tiles)
        row = np.concatenate([t[:h] for t in tiles], axis=1)
        head = np.zeros((16, row.shape[1], 3), np.uint8)
        cv2.putText(head, f"{f['type']}  {f['case']}", (3, 12), cv2.FONT_HERSHEY_SIMPLEX, 0.38, (255, 255, 255), 1,
                    cv2.LINE_AA)
        rows.append(np.concatenate([head, row], axis=0))
    w = max(r.shape[1] for r in rows)
    rows = [np.pad(r, ((0, 0), (0, w - r.shape[1]), (0, 0))) for r in rows]
    cv2.imwrite(str(path), np.concatenate(rows, axis=0))
    return Path(path)


def html_page(title: str, table_md: str, curves: Path, strips: list[tuple[str, Path]], ambiguity: Path | None = None,
              sections: str = "", files: tuple[str, ...] = ()) -> str:
    """A self-contained HTML page: the table, the curves and the failure strips (images inlined), any
    further sections (HTML), and links to the files written beside it."""
    fails = "".join(f"<h3>{html.escape(name)}</h3>{inline_png(p)}" for name, p in strips)
    links = " · ".join(f'<a href="{html.escape(f)}">{html.escape(f)}</a>' for f in files)
    return f"""<!doctype html><html><head><meta charset="utf-8"><title>{html.escape(title)}</title><style>
body{{font-family:sans-serif;margin:24px;color:#222}} table{{border-collapse:collapse;font-size:13px}}
td,th{{border:1px solid #ccc;padding:3px 7px;text-align:right}} th{{background:#f0f0f0}} td:first-child{{text-align:left}}
img{{max-width:100%}} h3{{margin-bottom:4px}}</style></head><body>
<h1>{html.escape(title)}</h1>{f"<p>Files: {links}</p>" if links else ""}<h2>Table II</h2>{markdown_html(table_md)}
<h2>Curves</h2>{inline_png(curves)}
{"<h2>Accuracy against measured ambiguity</h2>" + inline_png(ambiguity) if ambiguity else ""}
{sections}<h2>Worst failures at BLA_max</h2>{fails}</body></html>
"""


def bla_max_decisions(runs: Sequence[Path]) -> tuple[dict, dict]:
    """The runs' splits ({name: (cases, d, measure)}) and every mapper's answer per case at its BLA_max
    threshold ({mapper: {case id: answer}}; mappers without one are left out)."""
    from topobench_sim.io.split import read_split

    splits, decisions = {}, {}
    for run in runs:
        res = read_results(run)
        for p in res.params.get("splits", []):
            s = read_split(Path(p))
            splits[s.params.name] = (s.cases, s.params.d, s.params.measure)
        for name, doc in res.mappers.items():
            tau = (doc["operating_points"].get("bla_max") or {}).get("tau")
            if tau is not None:
                decisions[name if len(runs) == 1 else f"{name}@{Path(run).name}"] = load_predictions(run, name).at(tau)
    return splits, decisions


def ambiguity_figure(runs: Sequence[Path], path: Path, formats=("png",)) -> list[Path]:
    """Accuracy at BLA_max against measured ambiguity for every mapper of every run, one row per split."""
    from topobench_sim.report.ambiguity import accuracy_vs_ambiguity

    splits, decisions = bla_max_decisions(runs)
    return accuracy_vs_ambiguity({k: v[:2] for k, v in splits.items()}, decisions, path, formats)


def different_sources(runs: Sequence[Path]) -> bool:
    """Two runs over different cases (their splits' cases.jsonl digests differ): a transfer to report."""
    if len(runs) != 2:
        return False
    digests = [frozenset(v for k, v in read_results(r).provenance.get("inputs", {}).items() if k.endswith("cases.jsonl"))
               for r in runs]
    return digests[0] != digests[1]


def write_report(runs: Sequence[Path], out: Path, title: str = "TOPO-Bench-Sim report", worst: int = 4,
                 force: bool = False, formats=("png",)) -> tuple[str, int]:
    """The report folder of one or more runs: table.md, table.tex, the curves, accuracy against
    ambiguity and against the difficulty factors (factors.png, factors.md), a failure strip per mapper, for two runs of different sources the transfer from the
    first to the second (report/transfer.py), and index.html with all of them; returns (the Markdown
    table, the number of strips)."""
    from topobench_sim.io.atomic import staged_dir
    from topobench_sim.report.curves import curves_png
    from topobench_sim.report.factors import factor_section
    from topobench_sim.report.tables import table_ii_latex, table_ii_markdown
    from topobench_sim.report.transfer import transfer_section

    docs = merged_mappers(runs)
    table = table_ii_markdown(docs)
    with staged_dir(out, force) as tmp:
        (tmp / "table.md").write_text(table, encoding="utf-8")
        (tmp / "table.tex").write_text(table_ii_latex(docs), encoding="utf-8")
        curves_png(summaries_from_docs(docs), {k: d.get("score_range") for k, d in docs.items()}, tmp / "curves.png",
                   {k: d.get("score_label") for k, d in docs.items()}, formats)
        ambiguity_figure(runs, tmp / "ambiguity.png", formats)
        factors = factor_section(*bla_max_decisions(runs), tmp, formats)
        strips = []
        for run in runs:
            for name in merged_mappers([run]):  # every mapper the run scored, built-in or external
                label = name if len(runs) == 1 else f"{name}@{Path(run).name}"
                strip = failure_strip(worst_failures(run, name, worst), tmp / f"failures-{label}.png")
                if strip is not None:
                    strips.append((label, strip))
        sections = factors + (transfer_section(runs[0], runs[1], tmp, formats) if different_sources(runs) else "")
        files = tuple(sorted(p.name for p in tmp.iterdir() if p.suffix in (".md", ".tex", ".json")))
        (tmp / "index.html").write_text(html_page(title, table, tmp / "curves.png", strips, tmp / "ambiguity.png",
                                                  sections, files), encoding="utf-8")
    return table, len(strips)
