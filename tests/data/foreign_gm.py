"""A mapper written outside the benchmark (numpy and the file layouts only, no topobench_sim):
greedy matching on a split's stored descriptors, written as a per-keyframe score stream —
`case_id,frame,node,score` — and a graph file (the keyframe chain plus an edge per relocalisation).

    python tests/data/foreign_gm.py SPLIT MODEL_ID STREAM.csv GRAPHS.csv
"""

import csv
import json
import sys
from pathlib import Path

import numpy as np

split, model, stream_path, graph_path = Path(sys.argv[1]), sys.argv[2], Path(sys.argv[3]), Path(sys.argv[4])
desc = {}


def rows(ref):
    name = ref["traversal"]
    if name not in desc:
        desc[name] = np.load(split / "descriptors" / model / f"{name}.npy")
    return desc[name][ref["frames"]]


with open(stream_path, "w", newline="") as sf, open(graph_path, "w", newline="") as gf:
    stream, graph = csv.writer(sf), csv.writer(gf)
    stream.writerow(["case_id", "frame", "node", "score"])
    graph.writerow(["case_id", "a", "b"])
    for line in (split / "cases.jsonl").read_text().splitlines():
        case = json.loads(line)
        prior = [rows(case["map"])] + ([rows(case["intermediate"])] if case["intermediate"]["frames"] else [])
        nodes = np.concatenate(prior)
        sim = rows(case["test"]) @ nodes.T
        n = len(nodes)
        for a in range(n - 1):
            if a != len(case["map"]["frames"]) - 1:  # the map and the intermediate stretch are two chains
                graph.writerow([case["id"], a, a + 1])
        for t, row in enumerate(sim):
            j = int(np.argmax(row))
            stream.writerow([case["id"], t, j, repr(float(row[j]))])
            graph.writerow([case["id"], n + t, j])
