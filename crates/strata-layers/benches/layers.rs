//! Throughput bench: prisms per second on ONERA M6 fine (20 layers); the thread count is
//! rayon's (`RAYON_NUM_THREADS=1` for the single-thread figure; the output is the same for any
//! count). `cargo bench -p strata-layers --bench layers [-- PATH H0 N]`
//!
//! Besides wall time it prints the CPU time of the process (sum over its threads, from
//! `/proc/self/task/*/schedstat`), which is far less sensitive to other load on the machine.
//! `LAYERS_BENCH_NO_SUMMARY=1` skips the (slow) quality summary, e.g. for profiling.
//! `LAYERS_BENCH_REPEAT=K` runs the case K times and also prints the median and the best CPU
//! time (the speed of a shared machine varies from run to run; the output is the same).
//!
//! `LAYERS_BENCH_LINEARITY=1` instead prints the cost per wall triangle and layer (figures, not
//! asserted): ONERA M6 fine at 5, 10 and 20 layers, ONERA M6 coarse and A319 fine (122k
//! triangles) at 20, each with its CPU time, prisms per CPU-second and nanoseconds per
//! (wall triangle × layer built). A linear cost shows as about the same ns per triangle-layer.
//! The first rows use the quick-test h0 of the geometry READMEs (0.05 mm on ONERA M6, 0.5 mm
//! on the A319); the last two the h0 strata derives when none is given (1e-3 × the body size,
//! lowered to keep the last layer below the transition on most edges): thicker layers, which
//! cost more per cell in the intersection checks.

/// On-CPU time of all threads of this process in seconds (Linux; `None` elsewhere).
fn cpu_seconds() -> Option<f64> {
    let mut ns: u64 = 0;
    for e in std::fs::read_dir("/proc/self/task").ok()? {
        let s = std::fs::read_to_string(e.ok()?.path().join("schedstat")).ok()?;
        ns += s.split_whitespace().next()?.parse::<u64>().ok()?;
    }
    Some(ns as f64 * 1e-9)
}

#[path = "../tests/support/mod.rs"]
mod support;

/// One linearity row: `(label, path, h0 or None for the default, layers)`.
fn linearity_row(label: &str, path: &str, h0: Option<f64>, n: u32) {
    if !std::path::Path::new(path).exists() {
        println!("| {label} | SKIPPED: {path} not found |");
        return;
    }
    let s = support::read_stl(path);
    let p = strata_layers::LayerParams { first_height: h0, num_layers: n, ..Default::default() };
    let walls = vec![true; s.patches.len()];
    let c0 = cpu_seconds();
    let t = std::time::Instant::now();
    match strata_layers::generate_layers(&s, &walls, &p) {
        Ok(out) => {
            let dt = t.elapsed().as_secs_f64();
            let cpu = c0.zip(cpu_seconds()).map(|(a, b)| b - a).unwrap_or(f64::NAN);
            let tris = out.mesh.bnd_tris.len();
            // triangle-layers actually built: one cell per face and layer
            let cells = out.mesh.num_cells();
            println!(
                "| {label} | {:.4} | {tris} | {n} | {:.2} | {} | {cells} | {cpu:.2} | {dt:.2} | {:.0} | {:.0} |",
                out.params_used.first_height,
                out.stats.mean_layers,
                out.stats.num_prisms,
                out.stats.num_prisms as f64 / cpu,
                cpu * 1e9 / cells.max(1) as f64
            );
        }
        Err(e) => println!("| {label} | error: {e} |"),
    }
}

fn linearity() {
    let g = support::GEOMETRY;
    let fine = format!("{g}/onera_m6/onera_m6_full_fine.stl");
    println!("| case | h0 | wall triangles | layers | mean layers | prisms | cells | cpu s | wall s | prisms per cpu-s | cpu ns per cell (triangle-layer) |");
    println!("|---|---|---|---|---|---|---|---|---|---|---|");
    for n in [5, 10, 20] {
        linearity_row(&format!("onera_m6_fine h0 0.05 x{n}"), &fine, Some(0.05), n);
    }
    linearity_row("onera_m6_coarse h0 0.05 x20", &format!("{g}/onera_m6/onera_m6_full_coarse.stl"), Some(0.05), 20);
    let a319 = format!("{g}/a319_wing_body_tail/a319_fine.stl");
    linearity_row("a319_fine h0 0.05 x20", &a319, Some(0.05), 20);
    linearity_row("a319_fine h0 0.5 x20", &a319, Some(0.5), 20);
    linearity_row("onera_m6_fine derived h0 x20", &fine, None, 20);
    linearity_row("a319_fine derived h0 x20", &a319, None, 20);
}

fn main() {
    if std::env::var_os("LAYERS_BENCH_LINEARITY").is_some() {
        linearity();
        return;
    }
    let args: Vec<String> = std::env::args().skip(1).filter(|a| !a.starts_with("--")).collect();
    let path =
        args.first().cloned().unwrap_or_else(|| format!("{}/onera_m6/onera_m6_full_fine.stl", support::GEOMETRY));
    if !std::path::Path::new(&path).exists() {
        eprintln!("SKIPPED: {path} not found");
        return;
    }
    let h0: f64 = args.get(1).and_then(|v| v.parse().ok()).unwrap_or(0.05);
    let n: u32 = args.get(2).and_then(|v| v.parse().ok()).unwrap_or(20);
    println!("{path}: h0 {h0}, {n} layers, {} thread(s)", rayon::current_num_threads());
    let s = support::read_stl(&path);
    let p = strata_layers::LayerParams { first_height: Some(h0), num_layers: n, ..Default::default() };
    let walls = vec![true; s.patches.len()];
    // `LAYERS_BENCH_REPEAT=K`: K − 1 extra runs first, each printing its CPU time, then the
    // median and the best over all K (the machine's speed varies from run to run)
    let repeat: usize = std::env::var("LAYERS_BENCH_REPEAT").ok().and_then(|v| v.parse().ok()).unwrap_or(1).max(1);
    let mut cpus = Vec::new();
    for k in 1..repeat {
        let c0 = cpu_seconds();
        if let Ok(out) = strata_layers::generate_layers(&s, &walls, &p) {
            let cpu = c0.zip(cpu_seconds()).map(|(a, b)| b - a).unwrap_or(f64::NAN);
            println!("run {k}: cpu {cpu:.2}s, prisms per cpu-second {:.0}", out.stats.num_prisms as f64 / cpu);
            cpus.push(cpu);
        }
    }
    let t = std::time::Instant::now();
    let c0 = cpu_seconds();
    match strata_layers::generate_layers(&s, &walls, &p) {
        Ok(out) => {
            let dt = t.elapsed().as_secs_f64();
            let cpu = c0.zip(cpu_seconds()).map(|(a, b)| b - a).unwrap_or(f64::NAN);
            if std::env::var_os("LAYERS_BENCH_NO_SUMMARY").is_none() {
                println!("{}", support::summary(&path, &out));
            }
            // FNV-1a over the point bits and cell ids: equal for any thread count
            let mut hash: u64 = 0xcbf29ce484222325;
            let mut eat = |x: u64| {
                hash ^= x;
                hash = hash.wrapping_mul(0x100000001b3);
            };
            out.mesh.points.iter().flatten().for_each(|c| eat(c.to_bits()));
            out.mesh
                .prisms
                .iter()
                .flatten()
                .chain(out.mesh.pyramids.iter().flatten())
                .chain(out.mesh.tets.iter().flatten())
                .for_each(|v| eat(v.0 as u64));
            println!("output hash {hash:016x}");
            println!("cpu {cpu:.2}s, prisms per cpu-second {:.0}", out.stats.num_prisms as f64 / cpu);
            if !cpus.is_empty() {
                cpus.push(cpu);
                cpus.sort_by(f64::total_cmp);
                let (med, best) = (cpus[cpus.len() / 2], cpus[0]);
                let np = out.stats.num_prisms as f64;
                println!(
                    "over {} runs: median cpu {med:.2}s ({:.0} prisms per cpu-second), best {best:.2}s ({:.0})",
                    cpus.len(),
                    np / med,
                    np / best
                );
            }
            let tm = &out.stats.timings;
            println!(
                "prisms/s {:.0} (cells/s {:.0}); directions {:.2}s distances {:.2}s gaps {:.2}s elements {:.2}s intersections {:.2}s total {:.2}s",
                out.stats.num_prisms as f64 / dt,
                out.mesh.num_cells() as f64 / dt,
                tm.directions, tm.distances, tm.gaps, tm.elements, tm.intersections, dt
            );
            println!("not in a stage: setup {:.2}s commit {:.2}s finish {:.2}s", tm.setup, tm.commit, tm.finish);
        }
        Err(e) => println!("error: {e}"),
    }
}
