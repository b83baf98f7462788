#!/usr/bin/env python3
"""Open a report page in headless Chromium and check it (report/browser.py): no console error or
failed request, every image decodes, every link resolves, and a screenshot that is not blank.
Usage: scripts/check-report-page.py out/demo/report/index.html out/report-page.png [WIDTH HEIGHT]
(the README's docs/images/report-page.png is made this way, by scripts/sim-to-real.sh)."""

import argparse
import sys
from pathlib import Path

from topobench_sim.errors import InputError
from topobench_sim.report.browser import check_page


def main(argv: list[str]) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("page", type=Path, help="the report's index.html")
    ap.add_argument("screenshot", type=Path, help="where the PNG screenshot goes")
    ap.add_argument("size", type=int, nargs="*", default=[1280, 900], metavar="WIDTH HEIGHT",
                    help="the window in pixels (default 1280 900)")
    args = ap.parse_args(argv)
    if len(args.size) != 2:
        ap.error("give the size as WIDTH HEIGHT")
    try:
        check = check_page(args.page, args.screenshot, *args.size)
    except InputError as exc:
        print(f"check-report-page: error: {exc}", file=sys.stderr)
        return 2
    for line in check.problems:
        print(f"problem: {line}")
    print(f"{args.page}: {check.images} images and {check.links} links checked, {len(check.problems)} problems; "
          f"screenshot {check.size[0]}×{check.size[1]} → {args.screenshot}")
    return 1 if check.problems else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
