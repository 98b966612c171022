#!/usr/bin/env bash
# Scale study: `strata mesh` on one geometry (the A319 wing-body-tail) at several sizes, the
# coarse, fine and extra-fine surfaces at the quick (h0 0.5 mm, 20 layers) and RANS (h0 0.004 mm,
# 35 layers) settings of its README, growth 1.2. Prints one row per case: cells, wall and CPU
# seconds and peak RSS (GNU time -v), bytes of peak RSS per cell, and microseconds per cell of
# each stage of the report's `timings_s`; then the least-squares slope of log(time) against
# log(cells) for the wall time, the CPU time and each stage (1 = cost linear in cells).
#
# Usage: scripts/scale_study.sh BIN [CASE_FILTER]
#   BIN          the strata binary (e.g. target/release/strata)
#   CASE_FILTER  run only cases whose name contains it (e.g. coarse)
# Environment: GEOM (default ../shared/geometry/a319_wing_body_tail), OUT (default
# target/scale-study), TIMEOUT (wall seconds per case, default 180), MEM_GIB (address-space
# limit per case, default 12), THREADS (passed as --threads when set), FORMAT (output
# extension, default vtu; the mesh file is deleted after each case).
# A case over TIMEOUT or MEM_GIB is listed as SKIPPED with the reason and left out of the fit.
# REPORT_ONLY=1 prints the table again from the files of the last run in OUT.
set -uo pipefail
cd "$(dirname "$0")/.."
exe=${1:?usage: scripts/scale_study.sh BIN [CASE_FILTER]}
filter=${2:-}
[ -x "$exe" ] || { echo "not executable: $exe" >&2; exit 2; }
[ -x /usr/bin/time ] || { echo "needs GNU time (/usr/bin/time, Debian package time)" >&2; exit 2; }
g=${GEOM:-../shared/geometry/a319_wing_body_tail}
out=${OUT:-target/scale-study}
timeout_s=${TIMEOUT:-180}
mem_kib=$(( ${MEM_GIB:-12} * 1024 * 1024 ))
fmt=${FORMAT:-vtu}
threads=()
[ -n "${THREADS:-}" ] && threads=(--threads "$THREADS")
mkdir -p "$out"
rows="$out/rows.tsv"
[ -n "${REPORT_ONLY:-}" ] || : > "$rows"

# name, surface, first height (mm), layers
cases=(
  "coarse_quick a319_coarse 0.5 20"
  "fine_quick a319_fine 0.5 20"
  "coarse_rans a319_coarse 0.004 35"
  "xfine_quick a319_xfine 0.5 20"
  "fine_rans a319_fine 0.004 35"
  "xfine_rans a319_xfine 0.004 35"
)

for c in "${cases[@]}"; do
  [ -n "${REPORT_ONLY:-}" ] && break
  set -- $c
  name=$1 surf=$2 h0=$3 nl=$4
  [[ -n "$filter" && "$name" != *"$filter"* ]] && continue
  mesh="$out/$name.$fmt"
  echo "running $name: $surf, h0 $h0, $nl layers (timeout ${timeout_s} s)" >&2
  ( ulimit -v "$mem_kib"
    /usr/bin/time -v -o "$out/$name.time" timeout "$timeout_s" "$exe" mesh "$g/$surf.stl" -o "$mesh" \
      --first-height "$h0" --layers "$nl" --growth 1.2 --quiet "${threads[@]}" \
      --report "$out/$name.json" ) 2> "$out/$name.err"
  status=$?
  rm -rf "$mesh"
  if [ $status -eq 124 ]; then
    echo "SKIPPED $name: over ${timeout_s} s wall" | tee -a "$rows" >&2
    continue
  elif [ $status -ne 0 ]; then
    why=$(grep -v '^\s' "$out/$name.err" | head -c 300 | tr '\n' ' ')
    echo "SKIPPED $name: exit $status (memory limit ${MEM_GIB:-12} GiB or error: $why)" | tee -a "$rows" >&2
    continue
  fi
  printf "%s\t%s\t%s\t%s\n" "$name" "$surf" "$out/$name.json" "$out/$name.time" >> "$rows"
done

python3 - "$rows" <<'PY'
import json, math, re, sys

def gnu_time(path):
    t = open(path).read()
    num = lambda key: float(re.search(re.escape(key) + r":\s*([0-9.:]+)", t).group(1).split(":")[-1])
    wall = re.search(r"Elapsed \(wall clock\) time \(h:mm:ss or m:ss\):\s*(\S+)", t).group(1).split(":")
    wall_s = sum(float(x) * 60 ** i for i, x in enumerate(reversed(wall)))
    return wall_s, num("User time (seconds)") + num("System time (seconds)"), num("Maximum resident set size (kbytes)")

def slope(xs, ys):
    """Least-squares slope of log(y) against log(x)."""
    lx, ly = [math.log(x) for x in xs], [math.log(y) for y in ys]
    mx, my = sum(lx) / len(lx), sum(ly) / len(ly)
    sxx = sum((a - mx) ** 2 for a in lx)
    return sum((a - mx) * (b - my) for a, b in zip(lx, ly)) / sxx if sxx > 0 else float("nan")

stages = ["read", "layers", "tet", "merge", "check", "write"]
rows, skipped = [], []
for line in open(sys.argv[1]):
    if line.startswith("SKIPPED"):
        skipped.append(line.strip())
        continue
    name, surf, report, timing = line.rstrip("\n").split("\t")
    r = json.load(open(report))
    cells = sum(r["cells"].values())
    wall, cpu, rss_kib = gnu_time(timing)
    rows.append(dict(name=name, tris=r["input"]["triangles"], cells=cells, points=r["points"], wall=wall, cpu=cpu,
                     rss=rss_kib * 1024, st={k: r["timings_s"].get(k, 0.0) for k in stages}))

print("| case | triangles | cells | points | wall s | CPU s | CPU/wall | peak RSS MiB | RSS B/cell | "
      + " | ".join(f"{k} µs/cell" for k in stages) + " | wall µs/cell |")
print("|" + "---|" * (10 + len(stages)))
for x in sorted(rows, key=lambda x: x["cells"]):
    per = [1e6 * x["st"][k] / x["cells"] for k in stages]
    print(f"| {x['name']} | {x['tris']} | {x['cells']} | {x['points']} | {x['wall']:.1f} | {x['cpu']:.1f} | "
          f"{x['cpu'] / x['wall']:.2f} | {x['rss'] / 2**20:.0f} | {x['rss'] / x['cells']:.0f} | "
          + " | ".join(f"{p:.2f}" for p in per) + f" | {1e6 * x['wall'] / x['cells']:.2f} |")
for s in skipped:
    print(s)
def fit(label, group):
    if len(group) < 2:
        return
    cells = [x["cells"] for x in group]
    fits = [("wall", [x["wall"] for x in group]), ("CPU", [x["cpu"] for x in group]),
            ("peak RSS", [x["rss"] for x in group])]
    fits += [(k, [x["st"][k] for x in group]) for k in stages if all(x["st"][k] > 0 for x in group)]
    print(f"- {label} ({len(group)} cases): " + ", ".join(f"{k} {slope(cells, ys):.3f}" for k, ys in fits))

print()
print("slope of log(time) (and of log(peak RSS)) against log(cells):")
fit("all cases", rows)
for setting in sorted({x["name"].rsplit("_", 1)[-1] for x in rows}):
    fit(f"{setting} settings only", [x for x in rows if x["name"].endswith("_" + setting)])
PY
