#!/usr/bin/env bash
# Frames per second of the replay page of a 64-robot run (64room_005,
# 512², range 1000: 7 736 ticks), drawn by headless Chromium's software
# renderer at several zooms. The page's `#bench` mode scrubs to 120 ticks
# spread over the run, one frame each, and reports the mean milliseconds a
# frame took; 1000 / ms is the frame rate the page can sustain (playing
# adds nothing but a 16 ms timer, so it shows at most 60).
#
#   benches/replay-fps.sh            # builds the page in target/, prints the table
#
# A benchmark, not a test: the figures depend on the machine.
set -euo pipefail
cd "$(dirname "$0")/.."
browser=$(command -v chromium || command -v chromium-browser || command -v google-chrome || true)
[ -n "$browser" ] || { echo "no Chromium found (apt-get install chromium)" >&2; exit 1; }
cargo build --release --quiet
page=target/replay-64room.html
target/release/essaim run scenarios/scale/64room-r1000.ron --quiet --html "$page" > /dev/null
echo "page: $page, $(( $(stat -c %s "$page") / 1048576 )) MiB"
echo "| zoom (px/cell) | ms/frame | frames/s |"
echo "|---|---|---|"
for z in 1 4 12 30; do
  ms=$("$browser" --headless --no-sandbox --disable-gpu --virtual-time-budget=30000 \
       --dump-dom "file://$PWD/$page#t=3000&zoom=$z&bench" 2>/dev/null \
       | sed -n 's/.*<div id="bench" hidden="">\([0-9.]*\)<.*/\1/p')
  fps=$(python3 -c "print(f'{1000 / $ms:.0f}')")
  echo "| $z | $ms | $fps |"
done
