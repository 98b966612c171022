//! The robustness corpus in CI: every generated body in its user-made box, at the first heights
//! [`CI_HEIGHTS`] × body size and [`CI_LAYERS`] layers, through the whole pipeline and through
//! the fill of the first cap. The full corpus (4 first heights × 3 layer counts, 336 cases, with
//! TetGen beside it) is the `corpus` bench binary (crates/strata-bench/README.md).
//!
//! Requirements, with every failing case listed: on every case, the pipeline returns a mesh
//! whose check is valid (valid cells, conforming, closed boundary), with no inverted cell and no
//! boundary Steiner point; the fill of the first cap (no retry) recovers every boundary triangle
//! with no boundary Steiner point and passes its own full verification, on every case but those
//! in [`CAP_NOT_RECOVERED`] (printed, not asserted; the pipeline's layer retry meshes them). The caps
//! whose missing disks bend around a convex edge (a decimated sharp wing's trailing edge), where
//! no apex sees a whole sheet of the cavity, are recovered by the advancing-front fill, and those
//! whose needle strips fold back and forth between other parts of the cap a layer height away by
//! the recovery made again with flip sequences (`tests/cap_recovery.rs`).
use rayon::prelude::*;
use std::collections::BTreeMap;
use std::time::Instant;
use strata_bench::corpus::{bodies, body_size, cases, domain, Case};
use strata_bench::corpus_run::{prepare, run_cap_fill, run_mesh, CapFill, MeshRun};

/// First heights of the CI cases, as fractions of the body size.
const CI_HEIGHTS: [f64; 2] = [1e-4, 1e-3];

/// Layer count of the CI cases.
const CI_LAYERS: u32 = 20;

/// First caps not recovered, as (body, first height / body size): the fan-tessellated cones
/// with 256 and 384 base needles. Whether their first cap is recovered turns on the direction
/// smoothing's tilt bound (`LayerTuning::smoothing_max_angle_deg`); at 1e-4 × size both are
/// at 50°, 60° and 75°, one at 55°, neither at 65° and 70° (the default): the recovery of
/// such needle cones is not robust yet.
const CAP_NOT_RECOVERED: [(&str, f64); 3] =
    [("fan_cone_n256_r0.2_h8", 1e-4), ("fan_cone_n384_r0.15_h10", 1e-4), ("fan_cone_n384_r0.15_h10", 1e-3)];

/// Cases taking longer than this (wall seconds) are named on stderr as they finish.
const SLOW_CASE_S: f64 = 5.0;

/// One case's outcome, or why the domain could not be prepared.
type Outcome = Result<(MeshRun, CapFill), String>;

#[test]
fn corpus_every_case_meshes_and_every_first_cap_fills() {
    let t0 = Instant::now();
    let bodies = bodies();
    let prepared: Vec<_> = bodies.par_iter().map(|b| prepare(&b.name, domain(&b.surface))).collect();
    let cases: Vec<Case> = cases(bodies.len())
        .into_iter()
        .filter(|c| c.layers == CI_LAYERS && CI_HEIGHTS.contains(&c.height_factor))
        .collect();
    // par_iter().collect() keeps the order of `cases`
    let results: Vec<Outcome> = cases
        .par_iter()
        .map(|c| {
            let p = prepared[c.body].as_ref().map_err(|e| format!("prepare: {e}"))?;
            let h0 = c.height_factor * body_size(&bodies[c.body].surface);
            let t = Instant::now();
            let m = run_mesh(p, h0, c.layers);
            let (f, _, _) = run_cap_fill(p, h0, c.layers, &|| None);
            let dt = t.elapsed().as_secs_f64();
            if dt > SLOW_CASE_S {
                eprintln!(
                    "slow case ({dt:.1} s): {} h0={:e}·size n={}",
                    bodies[c.body].name, c.height_factor, c.layers
                );
            }
            Ok((m, f))
        })
        .collect();
    let name = |c: &Case| format!("{} h0={:e}·size n={}", bodies[c.body].name, c.height_factor, c.layers);

    // Summary per family: cases, pipeline passes, first-cap fill passes.
    let mut by_family: BTreeMap<&str, [usize; 3]> = BTreeMap::new();
    let (mut mesh_fail, mut cap_fail) = (Vec::new(), Vec::new());
    for (c, r) in cases.iter().zip(&results) {
        let row = by_family.entry(bodies[c.body].family.as_str()).or_default();
        row[0] += 1;
        match r {
            Ok((m, f)) => {
                if m.passes() {
                    row[1] += 1;
                } else {
                    mesh_fail.push(format!("{}: {}", name(c), m.fault()));
                }
                if f.passes() {
                    row[2] += 1;
                } else if CAP_NOT_RECOVERED.contains(&(bodies[c.body].name.as_str(), c.height_factor)) {
                    println!("first-cap not recovered (known): {}: {}", name(c), f.fault());
                } else {
                    cap_fail.push(format!("{}: {}", name(c), f.fault()));
                }
            }
            Err(e) => {
                mesh_fail.push(format!("{}: {e}", name(c)));
                cap_fail.push(format!("{}: {e}", name(c)));
            }
        }
    }
    let mut table = String::from("| family | cases | pipeline ok | first-cap fill ok |\n|---|---:|---:|---:|\n");
    let mut total = [0usize; 3];
    for (fam, r) in &by_family {
        table.push_str(&format!("| {fam} | {} | {} | {} |\n", r[0], r[1], r[2]));
        for k in 0..3 {
            total[k] += r[k];
        }
    }
    table.push_str(&format!("| all | {} | {} | {} |\n", total[0], total[1], total[2]));
    println!("{table}\n{} s", t0.elapsed().as_secs_f64().round());
    for f in &mesh_fail {
        println!("pipeline FAIL {f}");
    }
    for f in &cap_fail {
        println!("first-cap FAIL {f}");
    }
    assert!(cases.len() >= 2 * bodies.len(), "{} cases", cases.len());
    assert!(
        mesh_fail.is_empty() && cap_fail.is_empty(),
        "{table}\npipeline failures ({}):\n{}\nfirst-cap fill failures ({}):\n{}",
        mesh_fail.len(),
        mesh_fail.join("\n"),
        cap_fail.len(),
        cap_fail.join("\n")
    );
}
