"""The contact sheet of a building of several storeys that docs/worlds.md shows: the same poses on the
ground floor and on the floor above (built to one plan), and a ride in the lift — walking in, the
frames in the shut car, walking out on the other floor.

  .venv/bin/python scripts/storey-sheet.py --scene office-storeys --out docs/images/storeys-office.jpg
"""

from __future__ import annotations

import argparse
from pathlib import Path

import cv2
import numpy as np

from sheets import TILE, label_tile  # scripts/sheets.py


def _row(tiles: list[np.ndarray], n: int) -> np.ndarray:
    tiles = tiles + [np.zeros((TILE[1], TILE[0], 3), np.uint8)] * (n - len(tiles))
    return np.concatenate(tiles, axis=1)


def main() -> None:
    from topobench_sim.render.backends import get_renderer
    from topobench_sim.render.base import camera_model
    from topobench_sim.render.storeys import render_storey_route
    from topobench_sim.routes import RouteSpec
    from topobench_sim.routes.storeys import plan_storey_route
    from topobench_sim.world import Condition, load_recipe
    from topobench_sim.world.storeys import build_building

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scene", default="office-storeys")
    ap.add_argument("--out", type=Path, required=True)
    args = ap.parse_args()
    building = build_building(load_recipe(args.scene))
    cond = Condition("day")
    route = plan_storey_route(building, RouteSpec(("s0/corridor-0", "s0/core", "s1/core", "s1/corridor-0"), 0.5, seed=1))
    images, _ = render_storey_route(building, route, cond, seed=1)
    ride = np.flatnonzero(route.riding)
    picks = [ride[0] - 5, ride[0] - 1, *ride, ride[-1] + 1, ride[-1] + 4]
    n = len(picks)
    names = {int(i): ("ride (doors shut)" if route.riding[i] else f"floor {route.storey[i]}") for i in picks}
    ride_row = [label_tile(images[i][:, :, ::-1].copy(), f"{names[int(i)]}, t {route.t[i]:.0f} s") for i in picks]
    # The same poses on both floors: what the robot sees on the floor it mapped and on the one above.
    cam = camera_model(building.recipe.camera)
    places = [("s0/corridor-1", 0.0), ("s0/room-0", -np.pi / 2), ("s0/corridor-2", np.pi), ("s0/core", -np.pi / 2),
              ("s0/room-2", -np.pi / 2), ("s0/room-5", np.pi / 2), ("s0/corridor-3", np.pi)][:n]
    poses = np.array([[*building.centre(r)[1], cam.height_m, yaw] for r, yaw in places])
    rows = []
    for k, world in enumerate(building.storeys):
        shot = get_renderer("pyrender", world, cond, cam).render(poses)
        rows.append(_row([label_tile(img[:, :, ::-1].copy(), f"floor {k}: {r.split('/')[1]}") for img, (r, _) in zip(shot, places)],
                         n))
    sheet = np.concatenate(rows + [_row(ride_row, n)], axis=0)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    cv2.imwrite(str(args.out), sheet, [cv2.IMWRITE_JPEG_QUALITY, 85])
    print(f"{args.scene}: {len(images)} frames of the ride's route; sheet → {args.out}")


if __name__ == "__main__":
    main()
