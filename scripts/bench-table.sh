#!/usr/bin/env bash
# The README's benchmark table: `faultline check` and `faultline build` (with
# the generator's two plans and west-east section) of generated networks
# through the CLI, release build, median wall time of RUNS runs, peak memory
# of the build, and the growth exponent log(t2/t1)/log(n2/n1) between sizes.
#
# Usage: scripts/bench-table.sh [SIZES] [RUNS] [BIG_RUNS]
#   SIZES     space-separated fault counts (default "100 1000 10000")
#   RUNS      runs per measurement (default 5)
#   BIG_RUNS  runs of the build at 10,000 faults or more (default 3: a run
#             takes minutes)
# Networks: `gen_network N 40x30 1 --profiles` (with relations).
# NO_BUILD=1 uses the release binaries already built.
set -euo pipefail
sizes=${1:-"100 1000 10000"}
runs=${2:-5}
big_runs=${3:-3}
repo=$(cd "$(dirname "$0")/.." && pwd)
cd "$repo"
[ -n "${NO_BUILD:-}" ] || cargo build --release --quiet --bin faultline --example gen_network
bin=$repo/target/release/faultline
gen=$repo/target/release/examples/gen_network
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

# median of the numbers on stdin
median() { sort -g | awk '{a[NR]=$1} END {print (NR%2 ? a[(NR+1)/2] : (a[NR/2]+a[NR/2+1])/2)}'; }

# One run: "wall_seconds peak_kb" (wall to the microsecond, peak from `time`).
timed() {
  local t0 t1
  t0=$(date +%s.%N)
  if ! /usr/bin/time -f "%M" -o "$work/t" "$@" >/dev/null 2>"$work/err"; then
    echo "bench-table: failed: $*" >&2
    grep -m3 -E '^(error|  = note)' "$work/err" >&2 || true
    exit 1
  fi
  t1=$(date +%s.%N)
  echo "$(awk -v a="$t0" -v b="$t1" 'BEGIN{printf "%.4f", b-a}') $(tail -n1 "$work/t")"
}

echo "machine: $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ *//'), $(nproc) cores, $(free -g | awk '/Mem:/{print $2}') GB; load $(cut -d' ' -f1-3 /proc/loadavg)"
echo
echo "| faults | check, median | exponent | build with sections, median | exponent | build peak memory |"
echo "|---|---|---|---|---|---|"
prev_n="" prev_c="" prev_b=""
for n in $sizes; do
  f=$work/g$n.fault
  "$gen" "$n" 40x30 1 --profiles > "$f"
  : > "$work/c"
  for _ in $(seq "$runs"); do timed "$bin" check "$f" >> "$work/c"; done
  c=$(cut -d' ' -f1 "$work/c" | median)
  k=$runs; [ "$n" -ge 10000 ] && k=$big_runs
  : > "$work/b"
  for _ in $(seq "$k"); do timed "$bin" build -q "$f" -o "$work/out" >> "$work/b"; done
  b=$(cut -d' ' -f1 "$work/b" | median)
  peak=$(cut -d' ' -f2 "$work/b" | sort -g | tail -1)
  ec="" eb=""
  if [ -n "$prev_n" ]; then
    ec=$(awk -v a="$prev_c" -v b="$c" -v m="$prev_n" -v n="$n" 'BEGIN{printf "%.2f", log(b/a)/log(n/m)}')
    eb=$(awk -v a="$prev_b" -v b="$b" -v m="$prev_n" -v n="$n" 'BEGIN{printf "%.2f", log(b/a)/log(n/m)}')
  fi
  printf "| %s | %.3f s | %s | %.2f s | %s | %.2f GB |\n" "$n" "$c" "$ec" "$b" "$eb" \
    "$(awk -v k="$peak" 'BEGIN{print k/1048576}')"
  prev_n=$n prev_c=$c prev_b=$b
done
