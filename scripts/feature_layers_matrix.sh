#!/usr/bin/env bash
# The full-layers matrix of the multi-normal / symmetry issue: `strata layers` on every case at
# the RANS y+≈1 and the quick-test settings of its geometry README (growth 1.2), one row each:
# wall nodes at full layers, min layers, the seeds (stops of a node's own, not caused by a
# neighbour) by reason, the layers reached at trailing-edge, ridge and corner nodes (min/mean,
# the report's `layers.by_feature`), prism quality beside the paper's thresholds, and time.
# Usage: scripts/feature_layers_matrix.sh [strata-binary]   (OUT=dir, ONLY=substring, QUICK=0/1, RANS=0/1,
#        FLAGS="extra strata layers flags", e.g. FLAGS="--fans on"; TAG=suffix of the output files)
set -uo pipefail
cd "$(dirname "$0")/.."
exe=${1:-target/release/strata}
[ -x "$exe" ] || cargo build --release -p strata-cli
g=../shared/geometry
out=${OUT:-target/feature-layers-matrix}
mkdir -p "$out"
# the generated sharp-trailing-edge NACA 0012 wing (and the other shapes of the example)
[ -f "$out/shapes/naca_wing_sharp.stl" ] ||
  cargo run -q --release -p strata-bench --example cad_shapes -- "$out/shapes" > /dev/null
# name file rans_h0 rans_layers quick_h0 quick_layers
cases=(
  "onera_m6_coarse $g/onera_m6/onera_m6_full_coarse.stl 0.0016 35 0.05 20"
  "onera_m6_fine $g/onera_m6/onera_m6_full_fine.stl 0.0016 35 0.05 20"
  "a319_coarse $g/a319_wing_body_tail/a319_coarse.stl 0.004 35 0.5 20"
  "a319_fine $g/a319_wing_body_tail/a319_fine.stl 0.004 35 0.5 20"
  "hytrv_coarse $g/hytrv_lifting_body/hytrv_coarse.stl 0.003 35 0.1 20"
  "hemisphere_cylinder $g/hemisphere_cylinder_aft_closure/hemisphere_cylinder_aft_closure_full.stl 5e-5 30 1e-3 15"
  "naca0012_blunt $g/analytic/naca0012_wing_blunt.stl 4e-6 30 1e-4 25"
  "naca0012_sharp $out/shapes/naca_wing_sharp.stl 4e-6 30 1e-4 25"
  "cube_sharp $g/analytic/cube_sharp.stl 1e-5 30 1e-3 20"
)
printf "| case | setting | h0, layers | wall nodes | full %% | min | seeds | trailing edge min/mean | ridge min/mean | corner min/mean | rho<0.2 %% | skew>0.9 %% | inverted | layers s |\n"
printf "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n"
for c in "${cases[@]}"; do
  set -- $c
  name=$1 file=$2
  [ -n "${ONLY:-}" ] && [[ "$name" != *"$ONLY"* ]] && continue
  for setting in rans quick; do
    if [ "$setting" = rans ]; then
      [ "${RANS:-1}" = 1 ] || continue
      h=$3 n=$4
    else
      [ "${QUICK:-1}" = 1 ] || continue
      h=$5 n=$6
    fi
    tag=$name-$setting${TAG:-}
    # shellcheck disable=SC2086  # FLAGS is a list of flags
    if ! "$exe" layers "$file" -o "$out/$tag.vtu" --first-height "$h" --layers "$n" --growth 1.2 --quiet ${FLAGS:-} \
      --report "$out/$tag.json" 2> "$out/$tag.err"; then
      printf "| %s | %s | %s, %s | FAILED: %s |\n" "$name" "$setting" "$h" "$n" "$(head -c 300 "$out/$tag.err" | tr '\n' ' ')"
      continue
    fi
    python3 - "$out/$tag.json" "$name" "$setting" "$h" "$n" <<'PY'
import json, sys
r = json.load(open(sys.argv[1])); l = r["layers"]; q = r["quality"]
name, setting, h, n = sys.argv[2:6]
seeds = {}
for s in l["seeds"]["nodes"]:
    seeds[s["reason"]] = seeds.get(s["reason"], 0) + 1
seed_txt = ", ".join(f"{k} {v}" for k, v in sorted(seeds.items())) or "-"
if l["seeds"]["count"] > len(l["seeds"]["nodes"]):
    seed_txt += f" (of {l['seeds']['count']})"
f = l.get("by_feature", {})
def cls(k):
    c = f.get(k)
    return f"{c['min_layers']}/{c['mean_layers']:.1f} ({c['nodes']})" if c else "-"
print(f"| {name} | {setting} | {h}, {n} | {l['wall_nodes']} | {100*l['full_layer_fraction']:.2f} | {l['min_layers']} | {seed_txt} | "
      f"{cls('trailing_edge')} | {cls('ridge')} | {cls('corner')} | "
      f"{100*q['prism_scaled_aspect_ratio']['below_0_2_fraction']:.3f} | {100*q['prism_equiangle_skewness']['above_0_9_fraction']:.3f} | "
      f"{q['inverted']} | {r['timings_s']['layers']:.2f} |")
PY
  done
done
