//! Benchmark driver for strata-tet (not a test).
//!
//! `cargo run --release -p strata-tet --bin strata-tet-bench -- [N ...] [--sphere PATH]`:
//! Delaunay of N uniform random points (default 100k and 1M), then the sphere-in-box fill
//! (PATH defaults to `../shared/geometry/analytic/sphere.stl` relative to the workspace root).
//! Prints wall times, CPU (user) time and the peak resident memory (VmHWM) so far; pass `0`
//! as the only size to run the sphere fill alone; `--hash` also prints a hash of the Delaunay
//! output arrays (to check that a kernel change keeps the output slot for slot).
use std::time::Instant;
use strata_mesh::{BoundaryKind, Patch, PatchId, SurfaceMesh, VertexId};
use strata_tet::hilbert::SplitMix;
use strata_tet::{tetrahedralize_surface, TetParams};

fn status_kb(key: &str) -> f64 {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| {
            s.lines().find(|l| l.starts_with(key)).and_then(|l| l.split_whitespace().nth(1)?.parse::<f64>().ok())
        })
        .unwrap_or(0.0)
}

fn cpu_s() -> f64 {
    // utime from /proc/self/stat, in clock ticks (100 Hz on Linux)
    std::fs::read_to_string("/proc/self/stat")
        .ok()
        .and_then(|s| s.rsplit(')').next().and_then(|r| r.split_whitespace().nth(11)?.parse::<f64>().ok()))
        .unwrap_or(0.0)
        / 100.0
}

fn read_stl(path: &str) -> Option<SurfaceMesh> {
    let data = std::fs::read(path).ok()?;
    let n = u32::from_le_bytes([data[80], data[81], data[82], data[83]]) as usize;
    let mut map = std::collections::HashMap::new();
    let mut points = Vec::new();
    let mut tris = Vec::new();
    for i in 0..n {
        let rec = &data[84 + 50 * i..84 + 50 * (i + 1)];
        let mut t = [VertexId(0); 3];
        for (k, tk) in t.iter_mut().enumerate() {
            let mut key = [0u32; 3];
            for (c, kc) in key.iter_mut().enumerate() {
                let o = 12 + 12 * k + 4 * c;
                *kc = u32::from_le_bytes([rec[o], rec[o + 1], rec[o + 2], rec[o + 3]]);
            }
            let id = *map.entry(key).or_insert_with(|| {
                points.push(key.map(|b| f32::from_bits(b) as f64));
                points.len() as u32 - 1
            });
            *tk = VertexId(id);
        }
        tris.push(t);
    }
    Some(SurfaceMesh {
        points,
        tri_patch: vec![PatchId(0); tris.len()],
        tris,
        patches: vec![Patch::new("wall", BoundaryKind::Wall)],
    })
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let mut sizes = Vec::new();
    let mut sphere = String::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared/geometry/analytic/sphere.stl"));
    let mut i = 0;
    let mut hash = false;
    while i < args.len() {
        if args[i] == "--hash" {
            hash = true;
        } else if args[i] == "--sphere" && i + 1 < args.len() {
            sphere = args[i + 1].clone();
            i += 1;
        } else if let Ok(n) = args[i].parse() {
            sizes.push(n);
        }
        i += 1;
    }
    if sizes.is_empty() {
        sizes = vec![100_000, 1_000_000];
    }
    for n in sizes {
        if n < 4 {
            continue; // `0` runs the sphere fill alone (isolated peak memory)
        }
        let mut rng = SplitMix(42);
        let pts: Vec<[f64; 3]> = (0..n).map(|_| [rng.unit(), rng.unit(), rng.unit()]).collect();
        let (c0, t) = (cpu_s(), Instant::now());
        let (tds, ins) = strata_tet::delaunay::delaunay_with_stats(&pts).expect("delaunay");
        let (dt, dc) = (t.elapsed().as_secs_f64(), cpu_s() - c0);
        println!(
            "delaunay n={n}: wall {dt:.3} s, cpu {dc:.2} s, {} finite tets, {:.2} Mpts/s (cpu), peak RSS {:.0} MB",
            tds.num_finite_tets(),
            n as f64 / dc.max(1e-9) / 1e6,
            status_kb("VmHWM") / 1024.0
        );
        println!(
            "  walk steps/pt {:.2}, cavity tets/pt {:.2}",
            ins.num_walk_steps as f64 / n as f64,
            ins.num_cavity_tets as f64 / n as f64
        );
        if hash {
            // FNV-1a over the output arrays: equal hashes = the same output, slot for slot
            let mut h = 0xcbf2_9ce4_8422_2325u64;
            let mut eat = |x: u32| {
                h = (h ^ x as u64).wrapping_mul(0x0100_0000_01b3);
            };
            tds.tet_v.iter().flatten().for_each(|&x| eat(x));
            tds.tet_adj.iter().flatten().for_each(|&x| eat(x));
            tds.tet_flags.iter().for_each(|&x| eat(x as u32));
            tds.vertex_tet.iter().for_each(|&x| eat(x));
            println!("  output hash {h:016x}");
        }
    }
    match read_stl(&sphere) {
        None => println!("sphere-in-box: {sphere} not found, skipped"),
        Some(body) => {
            // farfield box 10x the body (faces split 4 x 4), normals inward
            let mut lo = [f64::INFINITY; 3];
            let mut hi = [f64::NEG_INFINITY; 3];
            for p in &body.points {
                for k in 0..3 {
                    lo[k] = lo[k].min(p[k]);
                    hi[k] = hi[k].max(p[k]);
                }
            }
            let ext = (0..3).map(|k| hi[k] - lo[k]).fold(0.0, f64::max);
            let c: Vec<f64> = (0..3).map(|k| 0.5 * (lo[k] + hi[k])).collect();
            let h = 5.0 * ext;
            let mut bx =
                strata_mesh::shapes::box_surface([c[0] - h, c[1] - h, c[2] - h], [c[0] + h, c[1] + h, c[2] + h], 4);
            for t in bx.tris.iter_mut() {
                t.swap(1, 2);
            }
            let mut s = body.clone();
            s.append(&bx);
            let (c0, t) = (cpu_s(), Instant::now());
            let out = tetrahedralize_surface(&s, &TetParams::default()).expect("fill");
            let (dt, dc) = (t.elapsed().as_secs_f64(), cpu_s() - c0);
            let tm = &out.timings;
            println!(
                "sphere-in-box: {} surface tris -> {} points, {} tets in wall {dt:.2} s (cpu {dc:.2} s): delaunay {:.2}, recover {:.2}, regions {:.2}, refine {:.2}, improve {:.2}; steiner interior {} boundary {}; dihedral min {:.2} max {:.2}, {} tets below 5 deg; peak RSS {:.0} MB",
                s.tris.len(),
                out.mesh.points.len(),
                out.mesh.tets.len(),
                tm.delaunay,
                tm.recover,
                tm.regions,
                tm.refine,
                tm.improve,
                out.steiner_interior,
                out.steiner_boundary,
                out.min_dihedral_deg,
                out.max_dihedral_deg,
                out.num_below_5deg,
                status_kb("VmHWM") / 1024.0
            );
        }
    }
}
