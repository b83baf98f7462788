"""The `topobench` command: parses arguments, calls the library, prints. Bad input exits 2 with one line."""

from __future__ import annotations

import argparse
import json
import logging
import sys
import time
from pathlib import Path

from topobench_sim import __version__
from topobench_sim.adapters import FORMATS
from topobench_sim.errors import InputError

log = logging.getLogger("topobench_sim")


class _Formatter(argparse.RawDescriptionHelpFormatter, argparse.ArgumentDefaultsHelpFormatter):
    pass


def _cmd_score(args: argparse.Namespace) -> int:
    from topobench_sim.report.tables import summary_markdown
    from topobench_sim.score import score_file, write_score_run

    started = time.time()
    summary = score_file(args.file, args.split)
    if args.out is not None:
        write_score_run(summary, args.file, args.out, args.split, force=args.force, started=started)
    if args.json:
        print(json.dumps(summary.to_json(), indent=2))
    else:
        print(summary_markdown(summary), end="")
        if args.out is not None:
            print(f"\nwrote {args.out}/results.json, sweep.csv, table.md")
    return 0


def _cmd_vpr_list(args: argparse.Namespace) -> int:
    from topobench_sim.vpr.registry import available

    rows = []
    for name, spec in available().items():
        try:
            model = spec.make()
            rows.append((name, model.id, str(model.dim), spec.licence, spec.description))
        except InputError as exc:
            rows.append((name, "not installed", "—", spec.licence, f"{spec.description}: {exc.fix or exc.what}"))
    widths = [max(len(r[i]) for r in rows + [("name", "id", "dim", "licence", "")]) for i in range(4)]
    print("  ".join(h.ljust(w) for h, w in zip(("name", "id", "dim", "licence"), widths)) + "  description")
    for r in rows:
        print("  ".join(c.ljust(w) for c, w in zip(r, widths)) + "  " + r[4])
    return 0


def _model(args: argparse.Namespace):
    from topobench_sim.vpr import WhitenedModel, get_model, load_whitening

    model = get_model(args.model)
    if getattr(args, "whitening", None):
        model = WhitenedModel(model, load_whitening(args.whitening))
    return model


def _cmd_embed(args: argparse.Namespace) -> int:
    from topobench_sim.vpr.cache import descriptor_root, embed_path, traversal_dirs

    model = _model(args)
    dirs = traversal_dirs(args.path)
    out = embed_path(model, args.path, batch=args.batch, progress=not args.quiet)
    rows = sum(len(d) for d in out.values())
    print(f"{model.id}: {rows} descriptors of {len(out)} traversal(s) in "
          f"{descriptor_root(dirs[0]) / 'descriptors' / model.id}")
    return 0


def _cmd_vpr_whiten(args: argparse.Namespace) -> int:
    import numpy as np

    from topobench_sim.io.atomic import refuse_overwrite
    from topobench_sim.vpr import fit_whitening, get_model
    from topobench_sim.vpr.cache import embed_path

    refuse_overwrite(args.out, args.force)
    model = get_model(args.model)
    desc = np.concatenate([d for p in args.paths for d in embed_path(model, p, progress=not args.quiet).values()])
    if len(desc) <= args.dim:
        raise InputError(args.paths[0], f"{len(desc)} training frames for {args.dim} dimensions",
                         "add traversals or lower --dim")
    w = fit_whitening(desc, args.dim, model.id)
    w.save(args.out)
    print(f"whitening {model.id}+pw{args.dim}-{w.digest} fitted on {len(desc)} frames → {args.out}")
    return 0


def _cmd_vpr_export(args: argparse.Namespace) -> int:
    from topobench_sim.vpr.export import export

    path = export(args.name, args.out)
    print(f"wrote {path} and {path.with_suffix('.json')}")
    return 0


def _cmd_vpr_agreement(args: argparse.Namespace) -> int:
    from topobench_sim.io.atomic import staged_dir
    from topobench_sim.report.plots import agreement_scatter
    from topobench_sim.report.tables import agreement_table
    from topobench_sim.vpr import get_model
    from topobench_sim.vpr.agreement import agreement, read_pairs

    pairs = read_pairs(args.pairs)
    names = [n.strip() for n in args.models.split(",") if n.strip()]
    result = agreement([get_model(n) for n in names], pairs, progress=not args.quiet)
    table = agreement_table(result)
    print(table)
    if args.out is not None:
        with staged_dir(args.out, args.force) as tmp:
            (tmp / "agreement.md").write_text(table + "\n", encoding="utf-8")
            lines = ["image_a,image_b," + ",".join(result.models)]
            lines += [f"{a},{b}," + ",".join(f"{s:.6f}" for s in result.scores[:, i])
                      for i, (a, b) in enumerate(result.pairs)]
            (tmp / "scores.csv").write_text("\n".join(lines) + "\n", encoding="utf-8")
            agreement_scatter(result.models, result.scores, result.correlation, tmp / "agreement.png")
        print(f"\nwrote {args.out}/agreement.md, scores.csv, agreement.png")
    return 0


def _condition(args: argparse.Namespace):
    from topobench_sim.world.conditions import LIGHTING_PRESETS, Condition

    if args.condition not in LIGHTING_PRESETS:
        raise InputError(args.condition, "unknown lighting preset", f"use one of {', '.join(LIGHTING_PRESETS)}")
    return Condition(lighting=args.condition, intensity=args.intensity, moved=args.moved, clutter=args.clutter,
                     seed=args.seed)


def _cmd_world_build(args: argparse.Namespace) -> int:
    from topobench_sim.io.atomic import dumps_json, staged_dir
    from topobench_sim.report.maps import world_map
    from topobench_sim.world import build_world, load_recipe, world_summary
    from topobench_sim.world.export import export_glb

    world = build_world(load_recipe(args.recipe))
    with staged_dir(args.out, args.force) as tmp:
        export_glb(world, tmp / "world.glb")
        (tmp / "world.json").write_text(dumps_json(world_summary(world)), encoding="utf-8")
        world_map(world, tmp / "map.png")
    print(f"{world.recipe.name}: {len(world.plan.regions)} regions, {len(world.elements)} objects, "
          f"{len(world.materials)} materials, {len(world.recipe.twins)} twins → {args.out}/world.glb, world.json, map.png")
    return 0


def _route_spec(args: argparse.Namespace):
    from topobench_sim.routes import RouteSpec

    sep = ";" if ";" in args.route else ","
    return RouteSpec(tuple(w.strip() for w in args.route.split(sep) if w.strip()), spacing=args.spacing, seed=args.seed)


def _cmd_world_render(args: argparse.Namespace) -> int:
    from topobench_sim.render.traversal import write_rendered_traversal
    from topobench_sim.routes import plan_route
    from topobench_sim.world import GeodesicOracle, build_world, load_recipe

    world = build_world(load_recipe(args.recipe))
    route = plan_route(world, GeodesicOracle(world.free), _route_spec(args))
    out = write_rendered_traversal(world, route, _condition(args), args.out, backend=args.renderer, seed=args.seed,
                                   force=args.force, progress=not args.quiet)
    print(f"{len(route.xy)} keyframes over {route.s[-1]:.1f} m → {out}")
    return 0


def _cmd_world_preview(args: argparse.Namespace) -> int:
    from topobench_sim.io.atomic import refuse_overwrite
    from topobench_sim.report.maps import world_map
    from topobench_sim.routes import plan_route
    from topobench_sim.world import GeodesicOracle, build_world, load_recipe

    refuse_overwrite(args.out, args.force)
    world = build_world(load_recipe(args.recipe))
    routes = []
    if args.route:
        route = plan_route(world, GeodesicOracle(world.free), _route_spec(args))
        routes.append((args.route, route.xy))
    world_map(world, args.out, routes)
    print(f"wrote {args.out}")
    return 0


def _cmd_sheet(args: argparse.Namespace) -> int:
    from topobench_sim.io.atomic import refuse_overwrite
    from topobench_sim.report.sheets import contact_sheet

    refuse_overwrite(args.out, args.force)
    print(f"wrote {contact_sheet(args.traversal, args.out, n=args.frames)}")
    return 0


def _executor(args: argparse.Namespace):
    from topobench_sim.executor import Executor

    if args.jobs < 1:
        raise InputError("--jobs", f"must be at least 1, got {args.jobs}")
    return Executor(args.executor, args.jobs)


def _add_executor(p: argparse.ArgumentParser, what: str) -> None:
    p.add_argument("--jobs", type=int, default=1, help=f"{what} in this many local processes (or Ray CPUs)")
    p.add_argument("--executor", choices=["local", "ray"], default="local",
                   help="local processes, or Ray tasks on the instance RAY_ADDRESS names (a local one if unset)")


def _cmd_generate(args: argparse.Namespace) -> int:
    from topobench_sim.generate.pipeline import generate
    from topobench_sim.generate.real import generate_real, is_real_recipe

    if is_real_recipe(args.recipe):
        result = generate_real(args.recipe, args.out, args.data, force=args.force, progress=not args.quiet)
        print("type  cases")
        for t, n in result["counts"].items():
            print(f"{t:<6}{n:>6}")
        print(f"from {len(result['per_map'])} map(s) → {args.out}")
        return 0

    report = generate(args.recipe, args.out, executor=_executor(args), force=args.force, progress=not args.quiet)
    print("type  target  achieved")
    for t, n in report["target"].items():
        print(f"{t:<6}{n:>6}{report['achieved'][t]:>10}")
    print(f"in band: {report['in_band']:.0%}; rounds: {len(report['rounds'])}; "
          f"report: {args.out}/generation/report.md")
    return 0


def _cmd_mine(args: argparse.Namespace) -> int:
    from topobench_sim.mine import mine

    split = mine(args.map, args.tests, args.out, model=args.model, whitening=args.whitening, t2=args.t2, L=args.L,
                 stride=args.stride, variants=args.variants.split(","), d=args.d, setting=args.setting, seed=args.seed,
                 force=args.force, progress=not args.quiet)
    counts = split.recipe["counts"]
    print(f"{len(split.cases)} cases ({', '.join(f'{t} {n}' for t, n in counts.items())}) → {args.out}")
    return 0


def _cmd_evaluate(args: argparse.Namespace) -> int:
    from topobench_sim.evaluate import evaluate, load_suite
    from topobench_sim.report.tables import table_ii_markdown

    suite = load_suite(args.suite) if args.suite else None
    names = [m.strip() for m in args.mappers.split(",") if m.strip()] if args.mappers else []
    if suite is None and not names and args.predictions is None:
        suite = load_suite(Path("eval/topobench.yaml"))
    doc = evaluate(args.splits, args.out, suite=suite, mappers=names, model=args.model, predictions=args.predictions,
                   executor=_executor(args), force=args.force, progress=not args.quiet)
    print(table_ii_markdown(doc), end="")
    print(f"\nwrote {args.out}/results.json, sweep.csv, predictions/, table.md, table.tex, curves.png")
    return 0


def _cmd_inspect(args: argparse.Namespace) -> int:
    from topobench_sim.io.atomic import refuse_overwrite
    from topobench_sim.viz.inspect import inspect_case, inspect_failures

    if args.out is not None:
        refuse_overwrite(args.out, args.force)
    if args.failures:
        path, n = inspect_failures(args.run, args.out, mapper=args.mapper, op=args.op, tau=args.tau, spawn=args.spawn)
        print(f"{n} failures → {path or 'viewer'}")
    elif args.case:
        path = inspect_case(args.run, args.case, args.out, mapper=args.mapper, op=args.op, tau=args.tau, spawn=args.spawn)
        print(f"wrote {path}" if path else "sent to the viewer")
    else:
        raise InputError(args.run, "nothing to inspect", "pass --case ID or --failures")
    return 0


def _cmd_report(args: argparse.Namespace) -> int:
    from topobench_sim.io.atomic import staged_dir
    from topobench_sim.report.compare import failure_strip, html_page, merged_mappers, summaries_from_docs, worst_failures
    from topobench_sim.report.curves import curves_png
    from topobench_sim.report.tables import table_ii_latex, table_ii_markdown

    docs = merged_mappers(args.runs)
    table = table_ii_markdown(docs)
    with staged_dir(args.out, args.force) as tmp:
        (tmp / "table.md").write_text(table, encoding="utf-8")
        (tmp / "table.tex").write_text(table_ii_latex(docs), encoding="utf-8")
        curves_png(summaries_from_docs(docs), {k: d.get("score_range") for k, d in docs.items()}, tmp / "curves.png")
        strips = []
        for run in args.runs:
            for name, doc in merged_mappers([run]).items():
                if "predictions" in doc.get("params", {}):
                    continue
                label = name if len(args.runs) == 1 else f"{name}@{run.name}"
                strip = failure_strip(worst_failures(run, name, args.worst), tmp / f"failures-{label}.png")
                if strip is not None:
                    strips.append((label, strip))
        (tmp / "index.html").write_text(html_page(args.title, table, tmp / "curves.png", strips), encoding="utf-8")
    print(table, end="")
    print(f"\nwrote {args.out}/index.html, table.md, table.tex, curves.png and {len(strips)} failure strips")
    return 0


def _cmd_import(args: argparse.Namespace) -> int:
    from topobench_sim.adapters import importers
    from topobench_sim.adapters.core import ImportReport

    fn = importers()[args.format]
    kwargs = {"force": args.force, "stride_m": args.stride_m}
    if args.format == "kitti":
        kwargs.update(sequence=args.sequence or "00", camera=args.camera or "image_0")
    if args.format in ("euroc", "robotcar", "rawseeds", "rover", "rosbag") and args.camera:
        kwargs["camera"] = args.camera
    if args.format in ("habitat", "folder") and args.poses is not None:
        kwargs["poses"] = args.poses
    if args.format == "habitat":
        kwargs["renderer"] = args.renderer
    elif args.renderer != "pyrender":
        raise InputError("--renderer", f"only the habitat format renders; {args.format} has its own images")
    report = ImportReport()
    trav = fn(args.root, args.out, report=report, **kwargs)
    for line in report.lines():
        print(line)
    print(f"{trav.name}: {len(trav.frames)} frames, {trav.frames[-1].s:.1f} m → {args.out}")
    return 0


def _cmd_verify(args: argparse.Namespace) -> int:
    from topobench_sim.io.atomic import refuse_overwrite, write_json_atomic
    from topobench_sim.io.manifest import manifest, pinned_form, verify

    if args.pin is not None:
        refuse_overwrite(args.pin, args.force)
        pinned = pinned_form(manifest(args.split))
        write_json_atomic(args.pin, pinned)
        print(f"pinned {len(pinned['groups'])} entries ({pinned['files']} files) of {args.split} → {args.pin}")
        return 0
    diffs = verify(args.split, args.against)
    for line in diffs:
        print(line)
    against = args.against or args.split / "manifest.json"
    print(f"{args.split}: {'matches' if not diffs else f'{len(diffs)} differences from'} {against}")
    return 1 if diffs else 0


def _cmd_stats(args: argparse.Namespace) -> int:
    from topobench_sim.io.atomic import staged_dir
    from topobench_sim.io.split import read_split
    from topobench_sim.report.stats import dataset_table, ratio_histograms, ratio_table

    splits = [(p, read_split(p)) for p in args.splits]
    table = dataset_table([(s.params.name, s.recipe.get("setting", "indoor"), s.cases) for _, s in splits])
    ratios = ratio_table([c for _, s in splits for c in s.cases])
    text = f"## Cases\n\n{table}\n\n## Measured ambiguity\n\n{ratios}\n"
    print(text, end="")
    if args.out is not None:
        with staged_dir(args.out, args.force) as tmp:
            (tmp / "stats.md").write_text(text + "\n![ratios](ratios.png)\n", encoding="utf-8")
            ratio_histograms({s.params.name: s.cases for _, s in splits}, tmp / "ratios.png")
        print(f"\nwrote {args.out}/stats.md, ratios.png")
    return 0


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of every subcommand, each with an example in its help."""
    parser = argparse.ArgumentParser(
        prog="topobench", formatter_class=_Formatter,
        description="Benchmark topological mappers under perceptual aliasing.",
        epilog=("the whole flow (what `make demo` runs):\n"
                "  topobench generate generators/demo.yaml --out out/demo/split --jobs 2\n"
                "  topobench evaluate out/demo/split --suite eval/topobench.yaml --out out/demo/run --jobs 2\n"
                "  topobench inspect out/demo/run --failures --mapper gm --out out/demo/failures-gm.rrd\n"
                "  topobench report out/demo/run --out out/demo/report\n"
                "each command's --help has its own examples"))
    parser.add_argument("--version", action="version", version=f"topobench {__version__}")
    parser.add_argument("-v", "--verbose", action="store_true", help="log progress details")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    p = sub.add_parser(
        "score", formatter_class=_Formatter,
        help="score outcomes or predictions produced by any mapper",
        description=(
            "Score a CSV of outcomes (case_id,type,success[,role,tau]) or, with --split, of\n"
            "predictions (case_id,tau,prediction) against a split's ground truth. Prints accuracy\n"
            "per type with 95% Jeffreys intervals and BLA; for a τ sweep also the operating points\n"
            "L_A.O.@0.90, L_A.O.@0.99 and BLA_max (chosen on val cases, applied to test cases)."),
        epilog=("examples:\n"
                "  topobench score outcomes.csv\n"
                "  topobench score tests/data/example-split/predictions.csv --split tests/data/example-split\n"
                "  topobench score outcomes.csv --json > scores.json"))
    p.add_argument("file", type=Path, help="outcomes or predictions CSV")
    p.add_argument("--split", type=Path, default=None, help="split folder, for a predictions CSV")
    p.add_argument("--json", action="store_true", help="print one JSON object (schema: docs/score-json.md)")
    p.add_argument("--out", type=Path, default=None, help="also write a run folder (results.json, sweep.csv, table.md)")
    p.add_argument("--force", action="store_true", help="overwrite --out if it exists")
    p.set_defaults(func=_cmd_score)

    p = sub.add_parser("embed", formatter_class=_Formatter, help="compute (or reuse) descriptors of a split or traversal",
                       description="Embed every frame of a split's traversals (or of one traversal) with a VPR model.\n"
                                   "Rows are cached per image hash under descriptors/<model-id>/ and reused.",
                       epilog="examples:\n  topobench embed out/demo-split --model effnet-lite0-gem\n"
                              "  topobench embed traversals/office-day --model seqslam")
    p.add_argument("path", type=Path, help="split folder or traversal folder")
    p.add_argument("--model", default="effnet-lite0-gem", help="model name (topobench vpr list) or path to an .onnx")
    p.add_argument("--whitening", type=Path, default=None, help="whitening .npz from `topobench vpr whiten`")
    p.add_argument("--batch", type=int, default=4, help="images per inference batch (4 is fastest for the default model on 2 cores)")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(func=_cmd_embed)

    vpr = sub.add_parser("vpr", help="VPR models: list, whiten, export, agreement",
                         description="Place-recognition models.").add_subparsers(dest="vpr_command", required=True,
                                                                                  metavar="COMMAND")
    p = vpr.add_parser("list", formatter_class=_Formatter, help="models that can be used here",
                       epilog="example:\n  topobench vpr list")
    p.set_defaults(func=_cmd_vpr_list)
    p = vpr.add_parser("whiten", formatter_class=_Formatter, help="fit PCA whitening on training traversals",
                       description="Fit mean removal and PCA whitening on traversals that are NOT evaluated.",
                       epilog="example:\n  topobench vpr whiten train/traversals/a train/traversals/b --out w.npz")
    p.add_argument("paths", type=Path, nargs="+", help="training splits or traversals")
    p.add_argument("--model", default="effnet-lite0-gem")
    p.add_argument("--dim", type=int, default=64, help="output dimensions")
    p.add_argument("--out", type=Path, required=True, help="whitening .npz to write")
    p.add_argument("--force", action="store_true", help="overwrite --out")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(func=_cmd_vpr_whiten)
    p = vpr.add_parser("export", formatter_class=_Formatter, help="export MegaLoc or BoQ to ONNX (needs torch + internet)",
                       description="Run on a machine with torch and internet; copy the .onnx and .json here and\n"
                                   "use the .onnx path as --model.",
                       epilog="example:\n  topobench vpr export megaloc --out models/")
    p.add_argument("name", choices=["megaloc", "boq"])
    p.add_argument("--out", type=Path, required=True, help="folder for NAME.onnx and NAME.json")
    p.set_defaults(func=_cmd_vpr_export)
    p = vpr.add_parser("agreement", formatter_class=_Formatter, help="correlation of models' similarity scores",
                       description="The paper's model-agreement analysis: Pearson correlation of each pair of\n"
                                   "models' cosine similarities over the same image pairs, and their mean.",
                       epilog="example:\n  topobench vpr agreement pairs.csv --models effnet-lite0-gem,seqslam --out agree/")
    p.add_argument("pairs", type=Path, help="CSV with columns image_a,image_b (relative to the CSV)")
    p.add_argument("--models", required=True, help="comma-separated model names or .onnx paths")
    p.add_argument("--out", type=Path, default=None, help="folder for agreement.md, scores.csv, agreement.png")
    p.add_argument("--force", action="store_true", help="overwrite --out")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(func=_cmd_vpr_agreement)

    world = sub.add_parser("world", help="synthetic worlds: build, render, preview",
                           description="Procedural indoor worlds from scenes/*.yaml recipes.").add_subparsers(
        dest="world_command", required=True, metavar="COMMAND")
    p = world.add_parser("build", formatter_class=_Formatter, help="build a world: .glb, summary and map",
                         epilog="example:\n  topobench world build scenes/corridor-rooms.yaml --out out/corridor")
    p.add_argument("recipe", type=Path)
    p.add_argument("--out", type=Path, required=True, help="folder for world.glb, world.json, map.png")
    p.add_argument("--force", action="store_true", help="overwrite --out")
    p.set_defaults(func=_cmd_world_build)

    def route_args(p: argparse.ArgumentParser, required: bool) -> None:
        p.add_argument("--route", required=required, default=None,
                       help="waypoints: region ids separated by commas (room-0,corridor-1,room-5), or points 'x,y;x,y'")
        p.add_argument("--spacing", type=float, default=0.5, help="keyframe spacing in metres of travel")
        p.add_argument("--seed", type=int, default=0, help="seed of heading jitter, odometry noise and condition")

    p = world.add_parser("render", formatter_class=_Formatter, help="render a traversal along a route",
                         epilog="example:\n  topobench world render scenes/corridor-rooms.yaml --route room-0,corridor-1,room-5 \\\n"
                                "      --condition dusk --out out/trav/corridor-dusk")
    p.add_argument("recipe", type=Path)
    route_args(p, True)
    p.add_argument("--condition", default="day", help="lighting preset: day, dusk, night")
    p.add_argument("--intensity", type=float, default=1.0, help="scale of all light")
    p.add_argument("--moved", type=float, default=0.0, help="share of movable objects shifted")
    p.add_argument("--clutter", type=int, default=0, help="clutter boxes added")
    p.add_argument("--renderer", default="pyrender", choices=["pyrender", "habitat"])
    p.add_argument("--out", type=Path, required=True, help="traversal folder to write")
    p.add_argument("--force", action="store_true", help="overwrite --out")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(func=_cmd_world_render)

    p = world.add_parser("preview", formatter_class=_Formatter, help="top-down map with regions, twins and a route",
                         epilog="example:\n  topobench world preview scenes/office-cubicles.yaml --route cubicle-0-0,cubicle-1-4 --out map.png")
    p.add_argument("recipe", type=Path)
    route_args(p, False)
    p.add_argument("--out", type=Path, required=True, help="PNG to write")
    p.add_argument("--force", action="store_true", help="overwrite --out")
    p.set_defaults(func=_cmd_world_preview)

    p = sub.add_parser("sheet", formatter_class=_Formatter, help="contact sheet of a traversal's frames",
                       epilog="example:\n  topobench sheet out/trav/corridor-dusk --out sheet.png")
    p.add_argument("traversal", type=Path, help="traversal folder (synthetic or imported)")
    p.add_argument("--out", type=Path, required=True, help="PNG to write")
    p.add_argument("--frames", type=int, default=12, help="frames on the sheet")
    p.add_argument("--force", action="store_true", help="overwrite --out")
    p.set_defaults(func=_cmd_sheet)

    p = sub.add_parser("generate", formatter_class=_Formatter, help="generate a synthetic split at a target ambiguity",
                       description="Render the worlds a generator recipe names, measure every candidate test window\n"
                                   "with the reference VPR model (whitened on training worlds), keep those in the\n"
                                   "requested ratio bands, and adjust twin fidelity in further rounds until the\n"
                                   "counts are filled. An interrupted run resumes when started again.",
                       epilog="examples:\n  topobench generate generators/demo.yaml --out out/demo-split --jobs 2\n"
                              "  RAY_ADDRESS=auto topobench generate generators/topobench-sim.yaml --out /shared/sim --executor ray\n"
                              "  topobench generate generators/real-openloris.yaml --data ~/data/openloris --out out/openloris")
    p.add_argument("recipe", type=Path)
    p.add_argument("--out", type=Path, required=True, help="split folder")
    _add_executor(p, "render")
    p.add_argument("--data", type=Path, default=None, help="downloaded dataset root, for generators/real-*.yaml recipes")
    p.add_argument("--force", action="store_true", help="discard an existing split and start over")
    p.add_argument("--quiet", action="store_true", help="no progress bars")
    p.set_defaults(func=_cmd_generate)

    p = sub.add_parser("mine", formatter_class=_Formatter, help="mine cases from real traversals (reference rules)",
                       description="Keyframe by similarity (≤ 0.8), find overlap by pose (1.5 m, 90°) and similarity\n"
                                   "(≥ T2), type every test window, and make A.O. cases from P.O. ones by deleting\n"
                                   "the overlap and a 3 m halo from the map.",
                       epilog="example:\n  topobench mine data/office1-1 data/office1-2 data/office1-3 --out out/office-split --t2 0.5")
    p.add_argument("map", type=Path, help="the mapping traversal")
    p.add_argument("tests", type=Path, nargs="+", help="test traversals of the same environment")
    p.add_argument("--out", type=Path, required=True, help="split folder")
    p.add_argument("--model", default="effnet-lite0-gem", help="reference VPR model")
    p.add_argument("--whitening", type=Path, default=None, help="whitening .npz fitted on training traversals "
                   "(default: fit on the map)")
    p.add_argument("--t2", type=float, default=0.35, help="similarity a ground-truth match must reach (0.35 or 0.5)")
    p.add_argument("--L", type=int, default=10, help="test keyframes per case")
    p.add_argument("--stride", type=int, default=2, help="keyframes between consecutive test windows")
    p.add_argument("--variants", default="loop,kidnapped")
    p.add_argument("--d", type=float, default=3.0, help="success radius in metres (indoor 3)")
    p.add_argument("--setting", choices=["indoor", "outdoor"], default="indoor")
    p.add_argument("--seed", type=int, default=0, help="seed of the validation roles")
    p.add_argument("--force", action="store_true")
    p.add_argument("--quiet", action="store_true")
    p.set_defaults(func=_cmd_mine)

    p = sub.add_parser("evaluate", formatter_class=_Formatter, help="run mappers over splits and score them",
                       description="Run the baselines (a suite, or --mappers) and/or score an external predictions\n"
                                   "file over one or more splits, one pass over each mapper's τ grid, and write the\n"
                                   "run folder: results.json, sweep.csv, predictions/, table.md, table.tex, curves.png.",
                       epilog="examples:\n  topobench evaluate out/demo-split --suite eval/topobench.yaml --out out/demo-run\n"
                              "  topobench evaluate out/demo-split --mappers gm,pbu --out out/run2 --jobs 2\n"
                              "  topobench evaluate out/demo-split --out out/run3 --executor ray\n"
                              "  topobench evaluate out/demo-split --predictions mine.csv --out out/mine")
    p.add_argument("splits", type=Path, nargs="+")
    p.add_argument("--suite", type=Path, default=None, help="evaluation suite (default eval/topobench.yaml)")
    p.add_argument("--mappers", default=None, help="comma-separated mapper names instead of (or besides) a suite")
    p.add_argument("--model", default=None, help="VPR model for the mappers' similarities (default: the split's reference)")
    p.add_argument("--predictions", type=Path, default=None, help="CSV case_id,tau,prediction from an external mapper")
    p.add_argument("--out", type=Path, required=True, help="run folder")
    _add_executor(p, "run mappers")
    p.add_argument("--force", action="store_true", help="overwrite --out")
    p.add_argument("--quiet", action="store_true", help="no progress bars")
    p.set_defaults(func=_cmd_evaluate)

    p = sub.add_parser("inspect", formatter_class=_Formatter, help="Rerun recording of a case or of all failures",
                       description="Re-run a mapper on a case at an operating point and record, step by step, the\n"
                                   "map and its graph, the test path, the test image beside the predicted, true and\n"
                                   "distractor keyframes, similarity against τ, and the decisions. Open the .rrd with\n"
                                   "the Rerun viewer (`rerun FILE.rrd`) or use --spawn.",
                       epilog="examples:\n  topobench inspect out/demo/run --case office-cubicles-dusk-041-loop --mapper gm --out case.rrd\n"
                              "  topobench inspect out/demo/run --failures --mapper pbu --op ao@0.90 --out failures.rrd")
    p.add_argument("run", type=Path, help="run folder written by evaluate")
    p.add_argument("--case", default=None, help="case id")
    p.add_argument("--failures", action="store_true", help="every failed test case, grouped by type")
    p.add_argument("--mapper", default=None, help="mapper of the run (default: the first)")
    p.add_argument("--op", default="bla_max", choices=["bla_max", "ao@0.90", "ao@0.99"], help="operating point")
    p.add_argument("--tau", type=float, default=None, help="a threshold instead of an operating point")
    p.add_argument("--out", type=Path, default=None, help=".rrd file to write")
    p.add_argument("--spawn", action="store_true", help="open the Rerun viewer instead")
    p.add_argument("--force", action="store_true", help="overwrite --out")
    p.set_defaults(func=_cmd_inspect)

    p = sub.add_parser("report", formatter_class=_Formatter, help="compare runs: one table, one set of curves, an HTML page",
                       epilog="example:\n  topobench report out/demo/run out/other-run --out out/report")
    p.add_argument("runs", type=Path, nargs="+", help="run folders written by evaluate")
    p.add_argument("--out", type=Path, required=True, help="folder for index.html, table.md, table.tex, curves.png")
    p.add_argument("--title", default="TOPO-Bench-Sim report")
    p.add_argument("--worst", type=int, default=4, help="failures shown per mapper")
    p.add_argument("--force", action="store_true", help="overwrite --out")
    p.set_defaults(func=_cmd_report)

    p = sub.add_parser("import", formatter_class=_Formatter, help="read a real dataset into a traversal folder",
                       description="Read a dataset in its published layout (docs/datasets.md): images associated with\n"
                                   "ground truth by time (interpolation and slerp, 0.5 s gap limit), yaw from the\n"
                                   "orientation or from travel, our z-up frame, travelled distance; every dropped\n"
                                   "frame is reported.",
                       epilog="examples:\n  topobench import openloris data/office1-1 --out traversals/office1-1\n"
                              "  topobench import kitti data/kitti --sequence 05 --out traversals/kitti-05 --stride-m 1\n"
                              "  topobench import habitat hm3d/val/00800-TEEsavR23oF/TEEsavR23oF.basis.glb --poses traj.txt "
                              "--out traversals/hm3d-800 --renderer habitat")
    p.add_argument("format", choices=FORMATS)
    p.add_argument("root", type=Path, help="the dataset (sequence) folder")
    p.add_argument("--out", type=Path, required=True, help="traversal folder to write")
    p.add_argument("--sequence", default=None, help="sequence (KITTI)")
    p.add_argument("--camera", default=None, help="camera folder (KITTI image_0, EuRoC cam0) or image topic (rosbag)")
    p.add_argument("--poses", type=Path, default=None, help="pose file (folder: TUM; habitat: TUM trajectory in habitat's frame)")
    p.add_argument("--stride-m", type=float, default=None, help="keep one frame per this many metres of travel")
    p.add_argument("--renderer", default="pyrender", choices=["pyrender", "habitat"],
                   help="habitat: render with our pyrender path or with habitat-sim itself (where installed)")
    p.add_argument("--force", action="store_true", help="overwrite --out")
    p.set_defaults(func=_cmd_import)

    p = sub.add_parser("verify", formatter_class=_Formatter, help="check a split against its manifest or a pinned one",
                       description="Hash every file of a split and compare it with the split's own manifest.json, or\n"
                                   "with a pinned manifest (one digest per traversal) such as the one shipped for the\n"
                                   "full benchmark; --pin writes that compact form. Exit 1 when anything differs.",
                       epilog="examples:\n  topobench verify out/sim --against generators/topobench-sim.manifest.json\n"
                              "  topobench verify out/sim --pin generators/topobench-sim.manifest.json --force")
    p.add_argument("split", type=Path)
    p.add_argument("--against", type=Path, default=None, help="pinned manifest (default: the split's manifest.json)")
    p.add_argument("--pin", type=Path, default=None, help="write the split's pinned manifest here instead")
    p.add_argument("--force", action="store_true", help="overwrite --pin")
    p.set_defaults(func=_cmd_verify)

    p = sub.add_parser("stats", formatter_class=_Formatter, help="dataset table and ambiguity distribution of splits",
                       epilog="example:\n  topobench stats out/demo-split out/openloris-split --out out/stats")
    p.add_argument("splits", type=Path, nargs="+")
    p.add_argument("--out", type=Path, default=None, help="folder for stats.md and ratios.png")
    p.add_argument("--force", action="store_true", help="overwrite --out")
    p.set_defaults(func=_cmd_stats)
    return parser


def main(argv: list[str] | None = None) -> int:
    """Entry point of the console script."""
    parser = build_parser()
    args = parser.parse_args(argv)
    logging.basicConfig(level=logging.INFO if args.verbose else logging.WARNING,
                        format="%(levelname)s %(name)s: %(message)s")
    try:
        return args.func(args)
    except InputError as exc:
        print(f"topobench: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("topobench: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
