//! Writer timings: each volume writer of strata-io (VTU, SU2, MSH 4.1 and 2.2, UGRID, OpenFOAM
//! polyMesh) on one mixed mesh, against a raw write of a buffer of the same size in the same
//! run, at each rayon thread count asked for.
//!
//! ```text
//! writers [--mesh FILE.vtu|.msh|...] [--n N] [--dir DIR] [--repeat R] [--threads 1,2] [--keep DIR]
//!         [--only NAME]
//! ```
//!
//! `--only NAME` times only the writers whose name contains `NAME` (e.g. `SU2`, `MSH`), for
//! instruction counts under callgrind. `--keep DIR` also leaves one copy of each output in `DIR`, to compare bytes across builds.
//!
//! Without `--mesh`, the mesh is synthesized ([`synthetic`]): an `N × N × N` block of cubes,
//! the lower 3/8 of the levels split into two prisms each (the layers, heights growing by 1.2),
//! the rest into six tets (Kuhn split), with jittered coordinates so that every float needs its
//! full 15–17 digits, as in a real mesh. `N = 80` gives 2.3M cells.
//!
//! Each write goes through `strata_io::write_volume` to a file in `--dir` (default: the system
//! temporary directory), so it includes the temporary file, the `fsync` and the rename; the
//! reference ("raw") writes the same number of bytes with `File::write_all` and `fsync`. Times
//! are the minimum over `--repeat` runs: wall and CPU (user + system, 10 ms ticks) seconds of
//! the write to the file, and wall seconds of the same writer into memory
//! (`write_volume_to` a `Vec`; not for the polyMesh directory), which is the formatting alone.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::Instant;

use strata_io::{write_volume, MshVersion, WriteOptions};
use strata_mesh::volume_topology::VolumeTopology;
use strata_mesh::{BoundaryKind, Patch, PatchId, VertexId, VolumeMesh};

struct Args {
    mesh: Option<PathBuf>,
    n: usize,
    dir: PathBuf,
    repeat: usize,
    threads: Vec<usize>,
    keep: Option<PathBuf>,
    only: Option<String>,
}

fn parse_args() -> Result<Args, String> {
    let mut a = Args {
        mesh: None,
        n: 80,
        dir: std::env::temp_dir(),
        repeat: 3,
        threads: vec![rayon::current_num_threads()],
        keep: None,
        only: None,
    };
    let mut it = std::env::args().skip(1);
    while let Some(k) = it.next() {
        let mut val = || it.next().ok_or_else(|| format!("{k} needs a value"));
        match k.as_str() {
            "--mesh" => a.mesh = Some(PathBuf::from(val()?)),
            "--n" => a.n = val()?.parse().map_err(|e| format!("--n: {e}"))?,
            "--only" => a.only = Some(val()?),
            "--keep" => a.keep = Some(PathBuf::from(val()?)),
            "--dir" => a.dir = PathBuf::from(val()?),
            "--repeat" => a.repeat = val()?.parse::<usize>().map_err(|e| format!("--repeat: {e}"))?.max(1),
            "--threads" => {
                a.threads = val()?
                    .split(',')
                    .map(|s| s.parse::<usize>().map_err(|e| format!("--threads: {e}")))
                    .collect::<Result<_, _>>()?
            }
            _ => return Err(format!("unknown argument {k}")),
        }
    }
    Ok(a)
}

/// A conforming mixed mesh of `n³` cubes: prisms in the lower `3n/8` levels, tets above.
fn synthetic(n: usize) -> VolumeMesh {
    let layers = 3 * n / 8;
    let mut m = VolumeMesh { points: synthetic_points(n, layers), ..Default::default() };
    let id = |i: usize, j: usize, k: usize| VertexId(((k * (n + 1) + j) * (n + 1) + i) as u32);
    for k in 0..n {
        for j in 0..n {
            for i in 0..n {
                // corners 0-1-2-3 counter-clockwise at level k, 4-7 above them
                let c: [VertexId; 8] =
                    std::array::from_fn(|q| id(i + (((q + 1) >> 1) & 1), j + ((q >> 1) & 1), k + (q >> 2)));
                if k < layers {
                    // bottom triangles (0,1,2) and (0,2,3): the diagonal of the Kuhn split below
                    m.prisms.push([c[0], c[1], c[2], c[4], c[5], c[6]]);
                    m.prisms.push([c[0], c[2], c[3], c[4], c[6], c[7]]);
                } else {
                    for t in [[0, 1, 2, 6], [0, 2, 3, 6], [0, 3, 7, 6], [0, 7, 4, 6], [0, 4, 5, 6], [0, 5, 1, 6]] {
                        m.tets.push([c[t[0]], c[t[2]], c[t[1]], c[t[3]]]);
                    }
                }
            }
        }
    }
    add_boundary(&mut m);
    m
}

/// Grid points with layer heights growing by 1.2 up to level `layers`, uniform above, and a
/// small smooth jitter in x and y (keeps the cells valid: under 1 % of a spacing).
fn synthetic_points(n: usize, layers: usize) -> Vec<[f64; 3]> {
    let h = 1.0 / n as f64;
    let mut z = vec![0.0f64; n + 1];
    for k in 1..=n {
        let dz = if k <= layers { 1e-3 * 1.2f64.powi(k as i32 - 1) } else { h };
        z[k] = z[k - 1] + dz;
    }
    let mut pts = Vec::with_capacity((n + 1).pow(3));
    for &zk in &z {
        for j in 0..=n {
            for i in 0..=n {
                let (x, y) = (i as f64 * h, j as f64 * h);
                let s = 0.009 * h * (7.0 * x + 3.0 * y + 11.0 * zk).sin();
                pts.push([x + s, y - s, zk]);
            }
        }
    }
    pts
}

/// The boundary faces (normal into the mesh): the bottom is the wall, the top the farfield,
/// the four sides symmetry.
fn add_boundary(m: &mut VolumeMesh) {
    let (tris, quads) = VolumeTopology::build(m).boundary_faces_inward(m);
    let zmax = m.points.iter().map(|p| p[2]).fold(0.0, f64::max);
    let side = |vs: &[VertexId]| -> PatchId {
        let z: Vec<f64> = vs.iter().map(|v| m.points[v.idx()][2]).collect();
        if z.iter().all(|&z| z == 0.0) {
            PatchId(0)
        } else if z.iter().all(|&z| z == zmax) {
            PatchId(1)
        } else {
            PatchId(2)
        }
    };
    m.bnd_tri_patch = tris.iter().map(|t| side(t)).collect();
    m.bnd_quad_patch = quads.iter().map(|q| side(q)).collect();
    m.bnd_tris = tris;
    m.bnd_quads = quads;
    m.patches = vec![
        Patch::new("wall", BoundaryKind::Wall),
        Patch::new("farfield", BoundaryKind::Farfield),
        Patch::new("sides", BoundaryKind::Symmetry),
    ];
}

/// Bytes under `p` (a file, or a directory's files recursively).
fn size_of_path(p: &Path) -> u64 {
    let Ok(md) = std::fs::metadata(p) else { return 0 };
    if md.is_file() {
        return md.len();
    }
    std::fs::read_dir(p).map(|rd| rd.flatten().map(|e| size_of_path(&e.path())).sum()).unwrap_or(0)
}

fn remove(p: &Path) {
    let _ = std::fs::remove_file(p);
    let _ = std::fs::remove_dir_all(p);
    let _ = std::fs::remove_file(strata_io::ugrid::mapbc_path(p));
}

/// One writer's figures: wall and CPU seconds to the file, wall seconds to memory, bytes.
struct Timing {
    wall: f64,
    cpu: f64,
    memory: Option<f64>,
    bytes: u64,
}

/// `write_volume` to `path` and, for single-file formats, `write_volume_to` a `Vec`; minimum
/// over `repeat` of each.
fn time_writer(path: &Path, m: &VolumeMesh, opts: &WriteOptions, repeat: usize) -> Result<Timing, String> {
    let mut t = Timing { wall: f64::INFINITY, cpu: f64::INFINITY, memory: None, bytes: 0 };
    let format = strata_io::Format::from_path(path).ok();
    for _ in 0..repeat {
        remove(path);
        let (c0, w0) = (cpu_s(), Instant::now());
        write_volume(path, m, opts).map_err(|e| e.to_string())?;
        t.wall = t.wall.min(w0.elapsed().as_secs_f64());
        t.cpu = t.cpu.min(cpu_s() - c0);
        t.bytes = size_of_path(path) + size_of_path(&strata_io::ugrid::mapbc_path(path));
        if let Some(f) = format {
            let mut buf = Vec::with_capacity(t.bytes as usize);
            let w0 = Instant::now();
            strata_io::write_volume_to("memory", &mut buf, f, m, opts).map_err(|e| e.to_string())?;
            let s = w0.elapsed().as_secs_f64();
            t.memory = Some(t.memory.map_or(s, |x: f64| x.min(s)));
        }
    }
    remove(path);
    Ok(t)
}

fn cpu_s() -> f64 {
    strata_bench::proc::self_cpu_s().unwrap_or(f64::NAN)
}

/// Wall seconds of writing `bytes` bytes with one `write_all` and `fsync`, minimum over `repeat`.
fn time_raw(path: &Path, bytes: u64, repeat: usize) -> Result<f64, String> {
    let buf: Vec<u8> = (0..bytes).map(|i| (i % 251) as u8).collect();
    let mut best = f64::INFINITY;
    for _ in 0..repeat {
        let t = Instant::now();
        let mut f = std::fs::File::create(path).map_err(|e| format!("{}: {e}", path.display()))?;
        f.write_all(&buf).and_then(|_| f.sync_all()).map_err(|e| format!("{}: {e}", path.display()))?;
        best = best.min(t.elapsed().as_secs_f64());
        remove(path);
    }
    Ok(best)
}

fn run() -> Result<(), String> {
    let a = parse_args()?;
    let t = Instant::now();
    let m = match &a.mesh {
        Some(p) => strata_io::read_volume(p).map_err(|e| e.to_string())?,
        None => synthetic(a.n),
    };
    let cells = m.num_cells();
    let mcells = cells as f64 / 1e6;
    println!(
        "mesh: {} ({} tets, {} pyramids, {} prisms, {} points, {} boundary faces; {:.1} s to make)",
        a.mesh.as_ref().map_or(format!("synthetic n={}", a.n), |p| p.display().to_string()),
        m.tets.len(),
        m.pyramids.len(),
        m.prisms.len(),
        m.points.len(),
        m.num_boundary_faces(),
        t.elapsed().as_secs_f64()
    );
    std::fs::create_dir_all(&a.dir).map_err(|e| format!("{}: {e}", a.dir.display()))?;
    let tag = std::process::id();
    let o = WriteOptions::default();
    let writers: [(&str, String, WriteOptions); 7] = [
        ("VTU binary", format!("w{tag}.vtu"), o),
        ("VTU ascii", format!("w{tag}a.vtu"), o.with_binary(false)),
        ("SU2", format!("w{tag}.su2"), o),
        ("MSH 4.1", format!("w{tag}.msh"), o),
        ("MSH 2.2", format!("w{tag}_22.msh"), o.with_msh_version(MshVersion::V22)),
        ("UGRID", format!("w{tag}.ugrid"), o),
        ("OpenFOAM", format!("w{tag}_polyMesh"), o),
    ];
    if let Some(keep) = &a.keep {
        std::fs::create_dir_all(keep).map_err(|e| format!("{}: {e}", keep.display()))?;
        for (_, file, opts) in &writers {
            let name = file.replace(&tag.to_string(), "");
            write_volume(keep.join(name), &m, opts).map_err(|e| e.to_string())?;
        }
    }
    println!(
        "| writer | threads | MB | wall s | CPU s | s per M cells | MB/s | to memory, s | raw MB/s | wall / raw |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|");
    for &nt in &a.threads {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(nt).build().map_err(|e| e.to_string())?;
        for (name, file, opts) in &writers {
            if a.only.as_ref().is_some_and(|o| !name.contains(o.as_str())) {
                continue;
            }
            let path = a.dir.join(file);
            let t = pool.install(|| time_writer(&path, &m, opts, a.repeat))?;
            let raw = time_raw(&a.dir.join(format!("raw{tag}")), t.bytes, a.repeat)?;
            let mb = t.bytes as f64 / 1e6;
            println!(
                "| {name} | {nt} | {mb:.0} | {:.3} | {:.2} | {:.3} | {:.0} | {} | {:.0} | {:.2} |",
                t.wall,
                t.cpu,
                t.wall / mcells,
                mb / t.wall,
                t.memory.map_or("–".to_string(), |s| format!("{s:.3}")),
                mb / raw,
                t.wall / raw
            );
        }
    }
    Ok(())
}

fn main() {
    if let Err(e) = run() {
        eprintln!("writers: {e}");
        std::process::exit(1);
    }
}
