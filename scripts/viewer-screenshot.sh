#!/usr/bin/env bash
# Screenshot the Rerun viewer on a recording without a display (Xvfb + Mesa's software Vulkan).
# Needs: apt-get install xvfb xauth mesa-vulkan-drivers. Usage: scripts/viewer-screenshot.sh FILE.rrd OUT.png
set -euo pipefail
xvfb-run -a -s "-screen 0 1600x1000x24" "$(dirname "$0")/../.venv/bin/rerun" "$1" \
  --screenshot-to "$2" --window-size 1600x1000 --renderer vulkan >/dev/null 2>&1
