//! `cargo run --release -p strata-bench --example fill_hash -- [--repeat N] STL [STL ...]`: the
//! surface fill of `tet_vs_tetgen fill` (the body in its farfield box, default `TetParams`) for
//! each STL, `N` times (default 1), printing the stage wall times, the refinement point count,
//! the quality figures and an FNV-1a hash of the output points and tets (equal hashes = the
//! same output mesh). A small driver for before/after comparisons and for profiling the fill
//! under callgrind.
use std::time::Instant;
use strata_bench::domain::{body_in_box, FARFIELD_DIVISIONS, FARFIELD_K_FOR_10X};
use strata_tet::TetParams;

fn main() {
    let mut args: Vec<String> = std::env::args().skip(1).collect();
    let mut repeat = 1usize;
    if let Some(k) = args.iter().position(|a| a == "--repeat") {
        repeat = args.get(k + 1).and_then(|v| v.parse().ok()).unwrap_or(1);
        args.drain(k..(k + 2).min(args.len()));
    }
    for path in &args {
        let body = match strata_io::read_surface(std::path::Path::new(path)) {
            Ok(b) => b,
            Err(e) => {
                eprintln!("{path}: {e}");
                std::process::exit(1);
            }
        };
        let dom = body_in_box(&body, FARFIELD_K_FOR_10X, FARFIELD_DIVISIONS);
        for _ in 0..repeat {
            let t = Instant::now();
            let out = match strata_tet::tetrahedralize_surface(&dom, &TetParams::default()) {
                Ok(o) => o,
                Err(e) => {
                    eprintln!("{path}: fill failed: {e}");
                    std::process::exit(1);
                }
            };
            let dt = t.elapsed().as_secs_f64();
            let mut h = 0xcbf2_9ce4_8422_2325u64;
            let mut eat = |x: u64| h = (h ^ x).wrapping_mul(0x0100_0000_01b3);
            out.mesh.points.iter().flatten().for_each(|c| eat(c.to_bits()));
            out.mesh.tets.iter().flatten().for_each(|v| eat(v.0 as u64));
            let tm = &out.timings;
            println!(
                "{path}: {} points {} tets, refine points {}, min dihedral {:.2}, max dihedral {:.2}, below 5 deg {}, hash {h:016x}; wall {dt:.3} s: validate {:.3} delaunay {:.3} recover {:.3} regions {:.3} refine {:.3} improve {:.3} total {:.3}",
                out.mesh.points.len(),
                out.mesh.tets.len(),
                out.refine_points,
                out.min_dihedral_deg,
                out.max_dihedral_deg,
                out.num_below_5deg,
                tm.validate,
                tm.delaunay,
                tm.recover,
                tm.regions,
                tm.refine,
                tm.improve,
                tm.total
            );
        }
    }
}
