#!/usr/bin/env bash
# Regenerates the studio screenshots in docs/images from the forms as built: runs `ilme demo` into
# a temporary folder, then `ilme studio --screenshot` on its project under the offscreen platform
# (no display needed). Usage: scripts/studio-screenshots.sh [build folder, default build/]
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${1:-$root/build}"
demo="$(mktemp -d)"
trap 'rm -rf "$demo"' EXIT
"$build/ilme" demo -o "$demo" >/dev/null
export QT_QPA_PLATFORM=offscreen
# pane, time (s), image
while read -r tab time image; do
  "$build/ilme" studio "$demo/demo.json" --tab "$tab" --time "$time" \
    --screenshot "$root/docs/images/$image.png"
  echo "docs/images/$image.png"
done <<'SHOTS'
calibrate 1.233 studio-calibrate
track 9.0 studio-track
map 2.6 studio-map
SHOTS
