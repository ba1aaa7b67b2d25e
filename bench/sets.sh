#!/bin/sh
# The measurement sets of the pipeline (tutorial 7, "Where it stands"): 152 inputs
# that `hexflow improve` is judged on, built from the project's generators
# and the public meshes of ../shared/data.
#
#   bench/sets.sh make DIR                    build the inputs into DIR
#   bench/sets.sh run DIR TAG [OPTION...]     hexflow improve on each input (OPTIONs passed on),
#                                             outputs, reports, logs and exit codes in DIR/out_TAG
#   bench/sets.sh summary DIR TAG [TAG2]      inputs meeting every target per set; with TAG2,
#                                             the inputs whose outcome differs
#
# Environment: HEXFLOW (default: build/hexflow of this checkout), JOBS (runs
# at a time, default 2), DATA (default: ../shared/data beside the checkout;
# its inputs are left out with a message when it is absent), SETS (run: a
# space-separated subset of gen snap fx s20 sd).
#
# The sets (the names the tutorials' tables use):
#   gen   generated, 36: voronoi --n 12 --grains 6 (vox_S, a voxel staircase),
#         --n 10 --grains 6 --perturb 0.3 (p3_S), --n 8 --grains 4 --perturb 0.35 (p35_S), S = 1..12
#   snap  snapped 12^3, 12: generate snapped --n 12 --grains 8, seeds 1..12 (snap_S)
#   fx    snapped 12^3, 68 more: the same, seeds 13..80 (f_S)
#   s20   snapped 20^3, 10: generate snapped --n 20 --grains 14, seeds 1..10 (s20_S)
#   sd    ../shared/data, 26: the hex meshes that load without options, and
#         the segmentations meshed by `hexflow mesh` (seg_NAME_EXT.vtk)
set -eu

here=$(cd "$(dirname "$0")" && pwd)
root=$(dirname "$here")
HEXFLOW=${HEXFLOW:-$root/build/hexflow}
JOBS=${JOBS:-2}
DATA=${DATA:-$(dirname "$root")/shared/data}

usage() {
  sed -n '6,11p' "$0" | sed 's/^# \{0,1\}//' >&2
  exit 2
}

[ $# -ge 2 ] || usage
cmd=$1
dir=$2
shift 2

need_hexflow() {
  if [ ! -x "$HEXFLOW" ]; then
    echo "sets.sh: $HEXFLOW is not an executable (build the project, or set HEXFLOW)" >&2
    exit 1
  fi
}

make_sets() {
  need_hexflow
  mkdir -p "$dir/gen" "$dir/snap" "$dir/fx" "$dir/s20" "$dir/sd"
  g() { "$HEXFLOW" generate "$@" >/dev/null; }
  s=1
  while [ $s -le 12 ]; do
    g voronoi --n 12 --grains 6 --seed $s -o "$dir/gen/vox_$s.vtk"
    g voronoi --n 10 --grains 6 --perturb 0.3 --seed $s -o "$dir/gen/p3_$s.vtk"
    g voronoi --n 8 --grains 4 --perturb 0.35 --seed $s -o "$dir/gen/p35_$s.vtk"
    g snapped --n 12 --grains 8 --seed $s -o "$dir/snap/snap_$s.vtk"
    s=$((s + 1))
  done
  while [ $s -le 80 ]; do
    g snapped --n 12 --grains 8 --seed $s -o "$dir/fx/f_$s.vtk"
    s=$((s + 1))
  done
  s=1
  while [ $s -le 10 ]; do
    g snapped --n 20 --grains 14 --seed $s -o "$dir/s20/s20_$s.vtk"
    s=$((s + 1))
  done
  if [ ! -d "$DATA" ]; then
    echo "sets.sh: $DATA not found: the set sd (26 inputs) is left out" >&2
  else
    for f in mesquite/1000hex-block-internal-bias.vtk mesquite/hex_5_tangled.vtk mesquite/hexes_4by2by2.vtk \
             mesquite/large_box_hex_1000.vtk mesquite/par_untangle_original_hex_mesh.1.0.vtk \
             mesquite/par_untangle_smoothed_hex_mesh.1.0.vtk mesquite/pave1.e.vtk mesquite/pave2.e.vtk \
             mesquite/pave3.e.vtk mesquite/pave_cyl.e.vtk hybridoctree_hex/bone.vtk hybridoctree_hex/glass2.vtk \
             mfem/beam-hex.mesh mfem/checker-3d.mesh neper/n5-hex.msh automesh/cube_1_10.exo \
             automesh/letter_f_3d.inp automesh/single_valence_03.inp automesh/single_valence_04_noise2.inp \
             automesh/sparse.inp; do
      ln -sf "$DATA/$f" "$dir/sd/$(basename "$f")"
    done
    for f in damask/20grains16x16x16.vti damask/20grains32x32x32.vti automesh/letter_f_3d.npy automesh/sparse.npy \
             automesh/spheres_radius_5.npy neper/tesr_elt_hex_n2-id1.tesr; do
      b=$(basename "$f")
      "$HEXFLOW" mesh "$DATA/$f" -o "$dir/sd/seg_${b%.*}_${b##*.}.vtk" >/dev/null
    done
  fi
  echo "sets.sh: $(ls "$dir"/gen "$dir"/snap "$dir"/fx "$dir"/s20 "$dir"/sd | grep -c '\.') inputs in $dir"
}

run_sets() {
  need_hexflow
  [ $# -ge 1 ] || usage
  tag=$1
  shift
  out="$dir/out_$tag"
  mkdir -p "$out"
  printf '%s\n' "$@" > "$out/options.txt"
  start=$(date +%s)
  for s in ${SETS:-gen snap fx s20 sd}; do
    [ -d "$dir/$s" ] && ls "$dir/$s"/* 2>/dev/null || true
  done | HEXFLOW=$HEXFLOW OUT=$out xargs -P "$JOBS" -I{} sh -c '
      f="$1"; shift; b=$(basename "$f"); b=${b%.*}
      rc=0; "$HEXFLOW" improve "$f" -o "$OUT/$b.vtk" --report "$OUT/$b.json" --quiet "$@" > "$OUT/$b.log" 2>&1 || rc=$?
      echo $rc > "$OUT/$b.rc"' sh {} "$@"
  echo "sets.sh: $(ls "$out" | grep -c '\.rc$') runs in $(($(date +%s) - start)) s -> $out"
}

case $cmd in
  make) make_sets ;;
  run) run_sets "$@" ;;
  summary)
    [ $# -ge 1 ] || usage
    if [ $# -ge 2 ]; then python3 "$here/sets_summary.py" "$dir/out_$1" "$dir/out_$2"
    else python3 "$here/sets_summary.py" "$dir/out_$1"; fi ;;
  *) usage ;;
esac
