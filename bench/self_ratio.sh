#!/bin/bash
# Self-collision cost: runs `drape run SCENE` with collision.self=false and =true in turn, three
# times each, and prints the best ms/frame stepping of each and their ratio.
# Usage: bench/self_ratio.sh [DRAPE_BINARY] SCENE [--set key=value ...]
set -euo pipefail
bin=build/drape
if [ $# -gt 0 ] && [ -f "$1" ] && [ -x "$1" ]; then bin=$1; shift; fi
if [ $# -lt 1 ]; then
  echo "usage: $0 [DRAPE_BINARY] SCENE [--set key=value ...]" >&2
  exit 2
fi
scene=$1
shift
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
run() {  # ms/frame stepping of one run with collision.self=$1
  local text v
  text=$("$bin" run "$scene" --out "$out/run" --force --set "collision.self=$1" "${@:2}" 2>&1) || true
  v=$(printf '%s\n' "$text" | sed -n 's/.*(\([0-9.]*\) ms\/frame stepping.*/\1/p')
  if [ -z "$v" ]; then
    printf '%s\n' "$text" | tail -n 3 >&2
    echo "$0: no timing from $bin run $scene --set collision.self=$1" >&2
    exit 1
  fi
  echo "$v"
}
off="" on=""
for _ in 1 2 3; do
  a=$(run false "$@")
  b=$(run true "$@")
  off=$(awk -v a="$a" -v b="$off" 'BEGIN { print (b == "" || a < b) ? a : b }')
  on=$(awk -v a="$b" -v b="$on" 'BEGIN { print (b == "" || a < b) ? a : b }')
done
awk -v s="$scene" -v off="$off" -v on="$on" \
  'BEGIN { printf "%s: without %.1f ms/frame, with %.1f ms/frame, ratio %.2f\n", s, off, on, on / off }'
