#!/usr/bin/env bash
# Runs `strata mesh` on the acceptance cases of OpenFOAM checkMesh, writes each as a polyMesh
# and prints a row per case: the tet dihedral minimum and count below 5° (strata's report),
# checkMesh's failed checks (the aspect-ratio check aside: a y+≈1 prism is over 1,000 by
# design) with max skewness, max non-orthogonality and max aspect ratio.
# Usage: scripts/checkmesh_matrix.sh [strata-binary]   (needs Debian's openfoam package; ONLY=substring,
#        FLAGS="extra strata mesh flags", e.g. FLAGS="--fans on"; EXTRA="name file h0 layers" adds a case)
set -uo pipefail
cd "$(dirname "$0")/.."
exe=${1:-target/release/strata}
[ -x "$exe" ] || cargo build --release -p strata-cli
g=../shared/geometry
out=${OUT:-target/checkmesh-matrix}
mkdir -p "$out"
rc=/usr/share/openfoam/etc/bashrc
[ -f "$rc" ] || { echo "SKIPPED: OpenFOAM not found ($rc)"; exit 0; }
cases=(
  "sphere $g/analytic/sphere.stl 1e-3 20"
  "cube_sharp $g/analytic/cube_sharp.stl 1e-3 20"
  "naca0012 $g/analytic/naca0012_wing_blunt.stl 1e-4 25"
  "onera_m6_coarse $g/onera_m6/onera_m6_full_coarse.stl 0.05 20"
  "hemisphere_cylinder $g/hemisphere_cylinder_aft_closure/hemisphere_cylinder_aft_closure_full.stl 1e-3 15"
  "a319_coarse $g/a319_wing_body_tail/a319_coarse.stl 0.5 20"
  ${EXTRA:+"$EXTRA"}
)
printf "| case | cells | tet dihedral min ° | tets < 5° | checkMesh failed (besides aspect) | max skewness | max non-orth ° | max aspect |\n|---|---|---|---|---|---|---|---|\n"
for c in "${cases[@]}"; do
  set -- $c
  name=$1 file=$2 h0=$3 nl=$4
  [ -n "${ONLY:-}" ] && [[ "$name" != *"$ONLY"* ]] && continue
  case=$out/$name
  rm -rf "$case"; mkdir -p "$case/system" "$case/constant"
  printf 'FoamFile { version 2.0; format ascii; class dictionary; object controlDict; }\napplication checkMesh; startFrom startTime; startTime 0; stopAt endTime; endTime 1; deltaT 1; writeControl timeStep; writeInterval 1;\n' > "$case/system/controlDict"
  printf 'FoamFile { version 2.0; format ascii; class dictionary; object fvSchemes; }\nddtSchemes { default steadyState; } gradSchemes { default Gauss linear; } divSchemes { default none; } laplacianSchemes { default Gauss linear corrected; } interpolationSchemes { default linear; } snGradSchemes { default corrected; }\n' > "$case/system/fvSchemes"
  printf 'FoamFile { version 2.0; format ascii; class dictionary; object fvSolution; }\nsolvers {}\n' > "$case/system/fvSolution"
  if ! timeout ${TIMEOUT:-900} "$exe" mesh "$file" -o "$case/constant/polyMesh" --first-height "$h0" --layers "$nl" --growth 1.2 --quiet ${FLAGS:-} --report "$case/report.json" 2> "$case/err"; then
    printf "| %s | FAILED: %s |\n" "$name" "$(head -c 300 "$case/err" | tr '\n' ' ')"
    continue
  fi
  (set +u; source "$rc" >/dev/null 2>&1; checkMesh -case "$case" > "$case/checkMesh.log" 2>&1)
  python3 - "$case" "$name" <<'PY'
import json, re, sys
case, name = sys.argv[1], sys.argv[2]
r = json.load(open(f"{case}/report.json")); log = open(f"{case}/checkMesh.log").read()
cells = sum(r["cells"].values())
failed = [l.strip() for l in log.splitlines() if l.strip().startswith("***")]
other = [f for f in failed if "aspect ratio" not in f.lower()]
skew = re.search(r"Max skewness = ([0-9.eE+-]+)", log)
north = re.search(r"Mesh non-orthogonality Max: ([0-9.eE+-]+)", log)
aspect = re.search(r"Max aspect ratio[:=] *([0-9.eE+-]+)", log)
q = r["quality"]["tet_dihedral_deg"]
print(f"| {name} | {cells} | {q['min']:.2f} | {r['tet']['below_5_deg']} | {len(other)}{': ' + '; '.join(other) if other else ''} | "
      f"{skew.group(1) if skew else '?'} | {north.group(1) if north else '?'} | {aspect.group(1) if aspect else '?'} |")
PY
done
