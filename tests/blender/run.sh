#!/bin/sh
# The Blender import test (CTest Blender.ImportsGlbPc2Mdd): a tiny run of the default scene
# written as OBJ, PC2, MDD and glb, then Blender headless checks all three imports
# (check_import.py). Usage: run.sh DRAPE BLENDER OUT_DIR
set -e
drape=$1 blender=$2 dir=$3
rm -rf "$dir"
"$drape" run drape --out "$dir" --quiet --frames 10 --set cloth.grid=[6,6] \
  --format obj,pc2,mdd,glb
exec "$blender" -b --factory-startup --python-exit-code 1 \
  --python "$(dirname "$0")/check_import.py" -- "$dir" 60 0 5 10
