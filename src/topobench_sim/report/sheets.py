"""Contact sheets: a grid of a traversal's frames, labelled, so a reader sees what the images look like."""

from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np

from topobench_sim.io.traversal import read_traversal
from topobench_sim.vpr.images import load_rgb


def contact_sheet(traversal_dir: Path, out: Path, n: int = 12, columns: int = 4, width: int = 240,
                  force: bool = False) -> Path:
    """Write a PNG of `n` evenly spaced frames of a traversal, each labelled with index and travelled distance."""
    from topobench_sim.io.atomic import refuse_overwrite

    refuse_overwrite(out, force)
    trav = read_traversal(traversal_dir)
    picks = np.unique(np.linspace(0, len(trav.frames) - 1, min(n, len(trav.frames))).round().astype(int))
    tiles = []
    for i in picks:
        fr = trav.frames[i]
        img = load_rgb(Path(traversal_dir) / fr.image)
        h = int(round(img.shape[0] * width / img.shape[1]))
        img = cv2.resize(img, (width, h), interpolation=cv2.INTER_AREA)
        cv2.rectangle(img, (0, 0), (width, 16), (0, 0, 0), -1)
        cv2.putText(img, f"#{fr.index}  s={fr.s:.1f} m", (4, 12), cv2.FONT_HERSHEY_SIMPLEX, 0.38, (255, 255, 255), 1,
                    cv2.LINE_AA)
        tiles.append(img)
    while len(tiles) % columns:
        tiles.append(np.zeros_like(tiles[0]))
    rows = [np.concatenate(tiles[r:r + columns], axis=1) for r in range(0, len(tiles), columns)]
    sheet = np.concatenate(rows, axis=0)
    title = np.zeros((22, sheet.shape[1], 3), np.uint8)
    cv2.putText(title, f"{trav.name}: {trav.meta.env}, {trav.meta.condition}, {len(trav.frames)} frames", (6, 15),
                cv2.FONT_HERSHEY_SIMPLEX, 0.45, (255, 255, 255), 1, cv2.LINE_AA)
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    cv2.imwrite(str(out), np.concatenate([title, sheet], axis=0)[:, :, ::-1])
    return out
