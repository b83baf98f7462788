#!/usr/bin/env python3
"""Open a report page in headless Chromium and check it (report/browser.py): no console error or
failed request, every image decodes, every link resolves, and a screenshot that is not blank.
Usage: scripts/check-report-page.py out/demo/report/index.html out/report-page.png [WIDTH HEIGHT]
(the README's docs/images/report-page.png is made this way, by scripts/sim-to-real.sh)."""

import sys
from pathlib import Path

from topobench_sim.errors import InputError
from topobench_sim.report.browser import check_page


def main(argv: list[str]) -> int:
    if len(argv) not in (2, 4):
        print(__doc__.strip().splitlines()[-2], file=sys.stderr)
        return 2
    size = (int(argv[2]), int(argv[3])) if len(argv) == 4 else (1280, 900)
    try:
        check = check_page(Path(argv[0]), Path(argv[1]), *size)
    except InputError as exc:
        print(f"check-report-page: error: {exc}", file=sys.stderr)
        return 2
    for line in check.problems:
        print(f"problem: {line}")
    print(f"{argv[0]}: {check.images} images and {check.links} links checked, {len(check.problems)} problems; "
          f"screenshot {check.size[0]}×{check.size[1]} → {argv[1]}")
    return 1 if check.problems else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
