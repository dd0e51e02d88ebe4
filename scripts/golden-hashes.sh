#!/usr/bin/env bash
# Prints one line per built-in scene, solver and thread count (1 and 2): the SHA-256 of the
# last OBJ frame after FRAMES frames, or "refused" with the exit code when the scene does not
# take that solver. Two builds give the same lines when a change keeps every result's bits.
#   scripts/golden-hashes.sh [DRAPE_BINARY] [FRAMES]   (default build/drape, 3 frames)
set -euo pipefail
drape=${1:-build/drape}
frames=${2:-3}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
scenes=$("$drape" scenes | awk '{print $1}')
solvers="symplectic-euler explicit-euler verlet implicit-euler xpbd projective"
for scene in $scenes; do
  for solver in $solvers; do
    for threads in 1 2; do
      out="$work/$scene-$solver-$threads"
      if "$drape" run "$scene" --out "$out" --frames "$frames" --quiet --checkpoint-every 0 \
           --set simulation.solver="$solver" --set simulation.threads="$threads" \
           >"$work/log" 2>&1; then
        last=$(ls "$out"/frame_*.obj | sort | tail -n 1)
        echo "$scene $solver $threads $(sha256sum "$last" | cut -c1-16)"
      else
        echo "$scene $solver $threads refused($?)"
      fi
      rm -rf "$out"
    done
  done
done
