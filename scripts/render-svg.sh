#!/usr/bin/env bash
# Renders an SVG to PNG with headless Chromium, at the SVG's own size
# (width/height in mm, px or unitless, at 96 px per inch) times SCALE.
#
#   scripts/render-svg.sh IN.svg OUT.png [SCALE]     (SCALE defaults to 2)
#
# Needs Debian's `chromium` (apt-get install -y chromium).
set -euo pipefail

if [ $# -lt 2 ] || [ $# -gt 3 ]; then
  echo "usage: $0 IN.svg OUT.png [SCALE]" >&2
  exit 2
fi
in=$1
out=$2
scale=${3:-2}
[ -f "$in" ] || { echo "$0: no such file: $in" >&2; exit 2; }

browser=$(command -v chromium || command -v chromium-browser || true)
if [ -z "$browser" ]; then
  echo "$0: chromium not found; install it with: apt-get install -y chromium" >&2
  exit 1
fi

# The root element's width and height, in CSS px.
px() {
  local attr=$1 value number unit
  value=$(tr '\n' ' ' <"$in" | grep -o "<svg[^>]*" | head -n 1 |
    grep -o "[[:space:]]$attr=\"[^\"]*\"" | head -n 1 | sed 's/.*="\(.*\)"/\1/')
  number=$(printf '%s' "$value" | sed 's/[a-z%]*$//')
  unit=$(printf '%s' "$value" | sed 's/^[0-9.+-eE]*//')
  [ -n "$number" ] || { echo 1000; return; }
  case "$unit" in
    mm) awk -v v="$number" 'BEGIN { printf "%d", v * 96 / 25.4 + 0.999 }' ;;
    cm) awk -v v="$number" 'BEGIN { printf "%d", v * 96 / 2.54 + 0.999 }' ;;
    in) awk -v v="$number" 'BEGIN { printf "%d", v * 96 + 0.999 }' ;;
    pt) awk -v v="$number" 'BEGIN { printf "%d", v * 96 / 72 + 0.999 }' ;;
    px | "") awk -v v="$number" 'BEGIN { printf "%d", v + 0.999 }' ;;
    *) echo 1000 ;;
  esac
}
width=$(px width)
height=$(px height)

profile=$(mktemp -d)
trap 'rm -rf "$profile"' EXIT
abs_in=$(cd "$(dirname "$in")" && pwd)/$(basename "$in")
abs_out=$(cd "$(dirname "$out")" && pwd)/$(basename "$out")
rm -f "$abs_out"

timeout 120 "$browser" --headless --no-sandbox --disable-gpu --disable-quic \
  --no-first-run --disable-background-networking --disable-component-update \
  --disable-sync --hide-scrollbars --user-data-dir="$profile" \
  --force-device-scale-factor="$scale" \
  --window-size="$width,$height" --screenshot="$abs_out" \
  "file://$abs_in" >/dev/null 2>&1 || true

if [ ! -s "$abs_out" ]; then
  echo "$0: chromium wrote no screenshot" >&2
  exit 1
fi
