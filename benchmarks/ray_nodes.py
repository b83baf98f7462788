"""Speed-up of `generate` per added Ray node process, and what losing a node costs, on this machine.

The tiny recipe (optionally with more worlds per round) is generated (a) in one process (`--jobs 1`,
no Ray), (b) on a Ray cluster of one node of one CPU, (c) on two nodes of one CPU each, and (d) on
two nodes whose worker node is killed (SIGKILL of its raylet and workers at once) as soon as it
renders; every split is compared file by file (sha256) with (a). The nodes are processes of this
machine (tests/ray_cluster.py): on one 2-core machine this measures the mechanism (scheduling,
retries, the same bytes), not a cluster, for the two nodes share the two cores with the driver,
which embeds and judges between rounds. Cluster start-up is timed apart and not counted in a run.

Run: .venv/bin/python benchmarks/ray_nodes.py [--recipe tiny] [--worlds 1] [--rounds 2] [--work DIR]
(four generations of the recipe per round: 5-7 min per round of the tiny recipe here, 12 min loaded)
"""

from __future__ import annotations

import argparse
import os
import re
import shutil
import sys
import tempfile
import time
from datetime import datetime
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from tests.ray_cluster import LocalCluster, drive, plain_env  # noqa: E402
from topobench_sim.io.manifest import manifest  # noqa: E402
from topobench_sim.recipes import copy_recipe  # noqa: E402

CONFIGS = ("local --jobs 1", "ray, 1 node", "ray, 2 nodes", "ray, 2 nodes, worker killed")
_DEAD = re.compile(r"^\[(\d{4}-\d\d-\d\d \d\d:\d\d:\d\d,\d{3}) .*Node is dead because the health check failed")


def write_recipe(name: str, worlds: int, folder: Path) -> Path:
    """The shipped recipe copied into `folder`, with `worlds` worlds per scene and round when more than one."""
    recipe = copy_recipe(name, folder, force=True)[0]
    if worlds > 1:
        recipe.write_text(recipe.read_text() + f"worlds: {worlds}\n")
    return recipe


def death_seen(cluster: LocalCluster) -> float | None:
    """When the head's GCS declared a node dead (epoch seconds), from its log."""
    for log in (cluster.root / "head").glob("session_*/logs/gcs_server.out"):
        for line in log.read_text(errors="replace").splitlines():
            if m := _DEAD.match(line):
                return datetime.strptime(m.group(1), "%Y-%m-%d %H:%M:%S,%f").timestamp()
    return None


def one_run(config: str, recipe: Path, out: Path) -> dict:
    """Generate `recipe` into `out` the way `config` says: wall seconds, the seconds during which some
    node rendered (sampled every 0.1 s), per node too, and for the killed worker when and what followed."""
    args = ["generate", recipe, "--out", out, "--quiet"]
    if config.startswith("local"):
        t0 = time.perf_counter()
        r = drive([*args, "--jobs", "1"], out.parent, plain_env())
        return {"wall": time.perf_counter() - t0, "rc": r.returncode, "err": r.stderr}
    with LocalCluster() as cluster:
        starts = []
        for _ in range(2 if "2 nodes" in config else 1):
            t0 = time.perf_counter()
            cluster.add_node(num_cpus=1)
            starts.append(round(time.perf_counter() - t0, 1))
        busy = {"any": 0.0, **{n.name: 0.0 for n in cluster.nodes}}
        killed: list[float] = []
        worker = cluster.nodes[-1]

        def watch() -> None:
            now = {n.name: bool(n.running("run_unit")) for n in cluster.nodes}
            for name, on in {**now, "any": any(now.values())}.items():
                busy[name] += 0.1 * on
            if "killed" in config and not killed and worker.rendering():
                killed.append(time.time())
                worker.kill()

        t0, began = time.perf_counter(), time.time()
        r = drive([*args, "--executor", "ray"], out.parent, cluster.env, watch)
        res = {"wall": time.perf_counter() - t0, "rc": r.returncode, "err": r.stderr, "starts": starts,
               "busy_s": {k: round(v, 1) for k, v in busy.items()}}
        if killed:
            dead = death_seen(cluster)
            res.update(killed_after=round(killed[0] - began, 1), retried="will be retried" in r.stdout + r.stderr,
                       detected_s=round(dead - killed[0], 1) if dead else None)
        return res


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--recipe", default="tiny")
    ap.add_argument("--worlds", type=int, default=1, help="worlds per scene and round (more renders per round)")
    ap.add_argument("--rounds", type=int, default=2, help="the configurations take turns this often; best kept")
    ap.add_argument("--work", type=Path, default=None)
    a = ap.parse_args()
    work = a.work or Path(tempfile.mkdtemp(prefix="ray-nodes-"))
    recipe = write_recipe(a.recipe, a.worlds, work / "recipe")
    print(f"recipe {a.recipe} (worlds {a.worlds}), {os.cpu_count()} cores, load average "
          f"{' '.join(f'{x:.1f}' for x in os.getloadavg())}; work {work}", flush=True)
    runs: dict[str, list[dict]] = {c: [] for c in CONFIGS}
    for k in range(a.rounds):
        for config in CONFIGS:
            out = work / f"r{k}" / re.sub(r"\W+", "-", config)
            out.parent.mkdir(parents=True, exist_ok=True)
            res = one_run(config, recipe, out)
            if res["rc"]:
                raise SystemExit(f"{config}: exit {res['rc']}: {res['err'][-2000:]}")
            res["same"] = manifest(out) == manifest(runs[CONFIGS[0]][0]["out"]) if runs[CONFIGS[0]] else True
            res["out"] = out
            runs[config].append(res)
            print(f"round {k} {config:<28} {res['wall']:7.1f} s  "
                  + "  ".join(f"{key} {res[key]}" for key in ("starts", "busy_s", "killed_after", "detected_s",
                                                              "retried", "same") if key in res),
                  flush=True)
    report(runs)
    print(f"load average at the end {' '.join(f'{x:.1f}' for x in os.getloadavg())}")
    if not a.work:
        shutil.rmtree(work, ignore_errors=True)


def report(runs: dict[str, list[dict]]) -> None:
    """Best wall time per configuration and the ratios between them."""
    best = {c: min(r["wall"] for r in rs) for c, rs in runs.items()}
    render = {c: min(r["busy_s"]["any"] for r in rs) for c, rs in runs.items() if "busy_s" in rs[0]}
    print(f"\n{'configuration':<30}{'best s':>8}{'render s':>10}  all runs (s)             same bytes as local")
    for c, rs in runs.items():
        walls = ", ".join(f"{r['wall']:.1f}" for r in rs)
        print(f"{c:<30}{best[c]:>8.1f}{render.get(c, float('nan')):>10.1f}  {walls:<24} {all(r['same'] for r in rs)}")
    local, one, two, lost = (best[c] for c in CONFIGS)
    print(f"\nspeed-up of the second node (1 node / 2 nodes): {one / two:.2f} of the run, "
          f"{render[CONFIGS[1]] / render[CONFIGS[2]]:.2f} of its rendering (time some node renders)")
    print(f"Ray on 1 node against one process (ray / local): {one / local:.2f}")
    print(f"2 nodes against one process (local / 2 nodes): {local / two:.2f}")
    print(f"a worker node lost mid-render (killed / undisturbed 2 nodes): {lost / two:.2f}")
    det = [r["detected_s"] for r in runs[CONFIGS[3]] if r.get("detected_s") is not None]
    if det:
        print(f"node declared dead by the head {', '.join(f'{d:.1f}' for d in det)} s after the kill")
    starts = [s for rs in runs.values() for r in rs for s in r.get("starts", [])[:1]]
    workers = [s for rs in runs.values() for r in rs for s in r.get("starts", [])[1:]]
    if starts:
        print(f"node start: head {min(starts):.1f}-{max(starts):.1f} s, worker "
              f"{min(workers, default=0):.1f}-{max(workers, default=0):.1f} s (not counted above)")


if __name__ == "__main__":
    main()
