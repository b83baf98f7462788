"""How many test keyframes a generated split rendered that no window could have used, by poses alone:
the ceiling of a render that skips them.

Issue 28 asked generation to skip, before drawing, the keyframes no candidate window of a still-wanted
type can include. Windows are L consecutive test keyframes, one ending every `stride` keyframes. A
window can be a revisit only if its last keyframe has pose ground truth against the map (DESIGN §3;
counting the loop variant's intermediate keyframes as well changes no keyframe here), and novel only
if every keyframe lies farther than the halo from the map; in the loop variant up to `intermediate`
keyframes before it belong to the case too. A test keyframe is counted usable when some such window,
or its intermediate stretch, includes it; the others are what a pose-level skip could save (most of
them a tour's last keyframe, which no window ends on at this stride). Round 0's test tours and the
later sessions are counted apart, and, for the sessions (which want P.O. only), the keyframes of no
possible revisit window. Only the traversals the split keeps are read: a test traversal that gave no
case was removed when the split was written, and its frames are not counted.

Run: .venv/bin/python benchmarks/render_usable.py out/sim
"""

from __future__ import annotations

import argparse
import json
import re
from pathlib import Path

import numpy as np

from topobench_sim.ambiguity.window import frame_poses, ground_truth, nearest_mapping_distance
from topobench_sim.io.traversal import read_frames


def usable(mapping, test, measure: dict, stride: int, intermediate: int) -> tuple[np.ndarray, np.ndarray]:
    """Per test keyframe: whether a possible revisit window (with its intermediate stretch) includes it,
    and whether a possible novel one does."""
    gt = [bool(m) for m in ground_truth(test, mapping, measure["gt_radius"], measure["gt_heading_deg"])]
    far = nearest_mapping_distance(test, mapping) > measure["halo"]
    n, L = len(gt), measure["L"]
    rev, nov = np.zeros(n, bool), np.zeros(n, bool)
    for end in range(L - 1, n, stride):
        first = end - L + 1
        if gt[end]:
            rev[max(0, first - intermediate):end + 1] = True
        if far[first:end + 1].all():
            nov[max(0, first - intermediate):end + 1] = True
    return rev, nov


def main() -> None:
    """Print, for round 0's test tours and for the sessions, the keyframes no window could have used."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("split", type=Path)
    args = ap.parse_args()
    doc = json.loads((args.split / "split.json").read_text())
    measure, recipe = doc["measure"], doc["recipe"]
    cases = [json.loads(line) for line in (args.split / "cases.jsonl").read_text().splitlines()]
    pairs = sorted({(c["map"]["traversal"], c["test"]["traversal"]) for c in cases})
    rows = {"round 0's test tours": [0, 0, 0], "sessions": [0, 0, 0]}

    def poses(name):
        return frame_poses(read_frames(args.split / "traversals" / name / "frames.csv"))

    for map_name, test_name in pairs:
        rev, nov = usable(poses(map_name), poses(test_name), measure, recipe["stride"], recipe["intermediate"])
        row = rows["sessions" if re.search(r"-s\d+$", test_name) else "round 0's test tours"]
        row[0] += len(rev)
        row[1] += int((~(rev | nov)).sum())
        row[2] += int((~rev).sum())
    print("| test tours | keyframes | in no possible window | in no possible revisit window |")
    print("|---|---|---|---|")
    for name, (n, none, no_revisit) in rows.items():
        if n:
            print(f"| {name} | {n} | {none} ({none / n:.1%}) | {no_revisit} ({no_revisit / n:.1%}) |")


if __name__ == "__main__":
    main()
