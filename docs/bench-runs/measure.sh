#!/usr/bin/env bash
# Times the large nearest runs of docs/performance.md and writes one TSV row
# per run: what, repeat, wall seconds, user seconds, peak RSS (KiB), events,
# trace hash. Usage, from the repository's root:
#
#   bash docs/bench-runs/measure.sh [REPEATS] > docs/bench-runs/DATE-MACHINE/large-runs.tsv
#
# The machine should be otherwise quiet; the runs alternate so that a drift
# of its speed spreads over all of them.
set -euo pipefail
repeats="${1:-3}"
cargo build --release --quiet
bin=target/release/essaim
map=tests/data/movingai/64room_005.map
printf 'run\trepeat\twall_s\tuser_s\tmax_rss_kib\tevents\ttrace_hash\n'
for k in $(seq 1 "$repeats"); do
  for run in range-1000 range-10; do
    case "$run" in
      range-1000) args=(run "$map" --robots 64 --start 5,5 --range 1000 --format json --quiet) ;;
      range-10) args=(run "$map" --robots 64 --start 5,5 --format json --quiet) ;;
    esac
    out=$( { /usr/bin/time -f 'TIME %e %U %M' "$bin" "${args[@]}"; } 2>&1 )
    read -r wall user rss < <(echo "$out" | sed -n 's/^TIME //p')
    events=$(echo "$out" | sed -n 's/.*"events": \([0-9]*\).*/\1/p')
    hash=$(echo "$out" | sed -n 's/.*"trace_hash": "\([0-9a-f]*\)".*/\1/p')
    printf '%s\t%s\t%s\t%s\t%s\t%s\t%s\n' "$run" "$k" "$wall" "$user" "$rss" "$events" "$hash"
  done
done
