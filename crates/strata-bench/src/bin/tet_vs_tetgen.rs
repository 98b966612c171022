//! strata vs TetGen 1.5, in one run, on the same inputs (issue #4).
//!
//! ```text
//! tet_vs_tetgen delaunay N [N ..]        random points in the unit cube: strata::delaunay vs `tetgen -V -NEF -z`
//! tet_vs_tetgen fill CASE|PATH [..]      body + farfield box 10x: tetrahedralize_surface vs `tetgen -pq1.414Y`,
//!                                        `tetgen -pq1.414mY` with strata's nodal sizes as `.mtr`, and `-pY`
//! tet_vs_tetgen all                      delaunay 100000 1000000 + fill of the six issue-#4 cases
//! options: --repeat R (3) --timeout S (300) --json FILE --md FILE --work DIR --geometry DIR
//!          --seed S (42) --no-bare (skip strata refine=false,quality=false vs -pY)
//!          --no-sized (skip `tetgen -pq1.414mY` with the `.mtr` of strata's sizes)
//!          --no-equal (skip `tetgen -pq1.414mY` with strata's sizes scaled until TetGen makes as
//!          many tets as strata: the like-for-like time at equal mesh size)
//! ```
//!
//! Every measured run is a separate child process (this binary re-invoked with `child-*`, or
//! `tetgen`), wrapped in `/usr/bin/time -v` for its peak RSS and killed after the timeout.
//!
//! Times are CPU seconds (the machine is shared, so wall time is mostly other people's load).
//! TetGen's are its own `-V` report, which is `clock()`, i.e. process CPU time: `Delaunay
//! seconds` for the kernel, and `Total running seconds − Output seconds` for the fills (TetGen
//! starts its clock after parsing the input). strata's are the child's user + system CPU time
//! (`/proc/self/stat`, 10 ms ticks; strata-tet is single-threaded) around the library call
//! only (no file I/O, no point generation). Wall times are reported beside (strata: the call;
//! TetGen: the whole process, which adds parsing the input text and writing the output). Each
//! case is repeated R times and the minimum is kept.
#![forbid(unsafe_code)]

use serde_json::{json, Value};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};
use strata_bench::domain::{body_in_box, hole_points, signed_volume, tri_rows, FARFIELD_DIVISIONS, FARFIELD_K_FOR_10X};
use strata_bench::proc::{on_path, run_measured, self_cpu_s, self_peak_rss_mib, Measured, Outcome};
use strata_bench::rng::random_points;
use strata_bench::stats::{tet_stats, TetStats};
use strata_bench::tetgen_files::{mtr_text, node_text, parse_ele, parse_node, smesh_text, write_text, TetgenLog};
use strata_tet::TetParams;

/// Label of the TetGen row that gets strata's sizing (`-m` with the `.mtr`).
const SIZED_LABEL: &str = " + .mtr (strata's nodal sizes h_v)";
/// The equal-size calibration stops when TetGen's tet count is within this fraction of strata's.
const EQUAL_TOL: f64 = 0.05;
/// At most this many calibration runs (one repeat each) before the measured one.
const EQUAL_MAX_TRIALS: usize = 6;

/// The fill cases of issue #4, relative to the shared geometry directory.
const CASES: [(&str, &str); 6] = [
    ("sphere", "analytic/sphere.stl"),
    ("cube_sharp", "analytic/cube_sharp.stl"),
    ("naca0012_wing_blunt", "analytic/naca0012_wing_blunt.stl"),
    ("onera_m6", "onera_m6/onera_m6_full_coarse.stl"),
    ("a319", "a319_wing_body_tail/a319_coarse.stl"),
    ("hemisphere_cylinder", "hemisphere_cylinder_aft_closure/hemisphere_cylinder_aft_closure_full.stl"),
];

#[derive(Clone)]
struct Opts {
    repeat: usize,
    timeout: Duration,
    json: Option<PathBuf>,
    md: Option<PathBuf>,
    work: PathBuf,
    geometry: PathBuf,
    seed: u64,
    bare: bool,
    sized: bool,
    equal: bool,
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let code = match run(&args) {
        Ok(c) => c,
        Err(e) => {
            eprintln!("tet_vs_tetgen: {e}");
            2
        }
    };
    std::process::exit(code);
}

fn run(args: &[String]) -> Result<i32, String> {
    let cmd = args.get(1).map(String::as_str).unwrap_or("");
    match cmd {
        "child-delaunay" => child_delaunay(&args[2..]),
        "child-fill" => child_fill(&args[2..]),
        "delaunay" | "fill" | "all" => {
            let (pos, opts) = parse_opts(&args[2..])?;
            let mut md = String::new();
            let mut js = serde_json::Map::new();
            md.push_str(&header(&opts));
            if cmd == "delaunay" || cmd == "all" {
                let ns: Vec<usize> = if cmd == "all" || pos.is_empty() {
                    vec![100_000, 1_000_000]
                } else {
                    pos.iter().map(|s| s.parse().map_err(|_| format!("bad N `{s}`"))).collect::<Result<_, _>>()?
                };
                let (m, j) = bench_delaunay(&ns, &opts)?;
                md.push_str(&m);
                js.insert("delaunay".into(), j);
            }
            if cmd == "fill" || cmd == "all" {
                let cases: Vec<(String, PathBuf)> = if cmd == "all" || pos.is_empty() {
                    CASES.iter().map(|(n, p)| (n.to_string(), opts.geometry.join(p))).collect()
                } else {
                    pos.iter().map(|s| resolve_case(s, &opts.geometry)).collect()
                };
                let (m, j) = bench_fill(&cases, &opts)?;
                md.push_str(&m);
                js.insert("fill".into(), j);
            }
            println!("{md}");
            if let Some(p) = &opts.md {
                std::fs::write(p, &md).map_err(|e| format!("{}: {e}", p.display()))?;
            }
            if let Some(p) = &opts.json {
                let v = Value::Object(js);
                std::fs::write(p, serde_json::to_string_pretty(&v).unwrap_or_default())
                    .map_err(|e| format!("{}: {e}", p.display()))?;
            }
            Ok(0)
        }
        _ => {
            eprintln!("usage: tet_vs_tetgen delaunay N.. | fill CASE|PATH.. | all  [--repeat R] [--timeout S] [--json F] [--md F] [--work DIR] [--geometry DIR] [--seed S] [--no-bare] [--no-sized] [--no-equal]");
            eprintln!("cases: {}", CASES.iter().map(|c| c.0).collect::<Vec<_>>().join(", "));
            Ok(2)
        }
    }
}

fn parse_opts(a: &[String]) -> Result<(Vec<String>, Opts), String> {
    let manifest = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let mut o = Opts {
        repeat: 3,
        timeout: Duration::from_secs(300),
        json: None,
        md: None,
        work: std::env::temp_dir().join("strata-bench-work"),
        geometry: manifest.join("../../../shared/geometry"),
        seed: 42,
        bare: true,
        sized: true,
        equal: true,
    };
    let mut pos = Vec::new();
    let mut i = 0;
    while i < a.len() {
        let val = |i: usize| a.get(i + 1).cloned().ok_or_else(|| format!("{} needs a value", a[i]));
        match a[i].as_str() {
            "--repeat" => o.repeat = val(i)?.parse().map_err(|_| "bad --repeat")?,
            "--timeout" => o.timeout = Duration::from_secs_f64(val(i)?.parse().map_err(|_| "bad --timeout")?),
            "--json" => o.json = Some(val(i)?.into()),
            "--md" => o.md = Some(val(i)?.into()),
            "--work" => o.work = val(i)?.into(),
            "--geometry" => o.geometry = val(i)?.into(),
            "--seed" => o.seed = val(i)?.parse().map_err(|_| "bad --seed")?,
            "--no-bare" => {
                o.bare = false;
                i += 1;
                continue;
            }
            "--no-sized" => {
                o.sized = false;
                i += 1;
                continue;
            }
            "--no-equal" => {
                o.equal = false;
                i += 1;
                continue;
            }
            s if s.starts_with("--") => return Err(format!("unknown option {s}")),
            s => {
                pos.push(s.to_string());
                i += 1;
                continue;
            }
        }
        i += 2;
    }
    o.repeat = o.repeat.max(1);
    std::fs::create_dir_all(&o.work).map_err(|e| format!("{}: {e}", o.work.display()))?;
    Ok((pos, o))
}

fn resolve_case(s: &str, geometry: &Path) -> (String, PathBuf) {
    if let Some((n, p)) = CASES.iter().find(|c| c.0 == s) {
        return (n.to_string(), geometry.join(p));
    }
    let p = PathBuf::from(s);
    let name = p.file_stem().map(|x| x.to_string_lossy().into_owned()).unwrap_or_else(|| s.to_string());
    (name, p)
}

fn header(o: &Opts) -> String {
    let tetgen = on_path("tetgen").map(|p| p.display().to_string()).unwrap_or_else(|| "NOT FOUND".into());
    let cpu = std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("model name"))
                .map(|l| l.split(':').nth(1).unwrap_or("").trim().to_string())
        })
        .unwrap_or_default();
    let ncpu = std::thread::available_parallelism().map(|n| n.get()).unwrap_or(1);
    format!(
        "# strata vs TetGen 1.5\n\nMachine: {cpu}, {ncpu} CPU(s), shared with other jobs (timings are noisy). \
         tetgen: {tetgen}. Each figure is the minimum over {} run(s); peak memory = max RSS of the child process \
         (GNU time), maximum over the runs. Timeout {} s per run.\n\n",
        o.repeat,
        o.timeout.as_secs()
    )
}

fn self_exe() -> String {
    std::env::current_exe().map(|p| p.to_string_lossy().into_owned()).unwrap_or_else(|_| "tet_vs_tetgen".into())
}

fn s(v: impl Into<String>) -> String {
    v.into()
}

/// The JSON object a `child-*` prints as its last stdout line.
fn child_json(m: &Measured) -> Option<Value> {
    m.stdout.lines().rev().find_map(|l| serde_json::from_str::<Value>(l).ok())
}

fn outcome_text(m: &Measured) -> String {
    match &m.outcome {
        Outcome::Ok => "ok".into(),
        Outcome::Timeout => "TIMEOUT".into(),
        Outcome::Failed(c) => {
            let last = m.stderr.lines().filter(|l| !l.trim().is_empty()).take(3).collect::<Vec<_>>().join(" / ");
            format!("FAILED (exit {}): {}", c.map(|c| c.to_string()).unwrap_or_else(|| "signal".into()), last)
        }
        Outcome::SpawnError(e) => format!("SPAWN ERROR: {e}"),
    }
}

/// Minimum over runs of `Some(t)`, and the maximum peak RSS.
fn fold_runs(times: &[Option<f64>], rss: &[Option<f64>]) -> (Option<f64>, Option<f64>) {
    let t = times.iter().flatten().copied().fold(None, |a: Option<f64>, x| Some(a.map_or(x, |a| a.min(x))));
    let r = rss.iter().flatten().copied().fold(None, |a: Option<f64>, x| Some(a.map_or(x, |a| a.max(x))));
    (t, r)
}

fn f3(x: Option<f64>) -> String {
    x.map(|v| format!("{v:.3}")).unwrap_or_else(|| "–".into())
}
fn f0(x: Option<f64>) -> String {
    x.map(|v| format!("{v:.0}")).unwrap_or_else(|| "–".into())
}
fn ratio(a: Option<f64>, b: Option<f64>) -> Option<f64> {
    match (a, b) {
        (Some(a), Some(b)) if b > 0.0 => Some(a / b),
        _ => None,
    }
}

// ---------------------------------------------------------------------------------------------
// Delaunay of random points

fn child_delaunay(a: &[String]) -> Result<i32, String> {
    let n: usize = a.first().and_then(|x| x.parse().ok()).ok_or("child-delaunay N SEED")?;
    let seed: u64 = a.get(1).and_then(|x| x.parse().ok()).ok_or("child-delaunay N SEED")?;
    let pts = random_points(n, seed);
    let c0 = self_cpu_s();
    let t = Instant::now();
    let r = strata_tet::delaunay(&pts);
    let dt = t.elapsed().as_secs_f64();
    let cpu = c0.and_then(|c0| self_cpu_s().map(|c1| c1 - c0));
    let v = match r {
        Ok(tds) => {
            json!({"ok": true, "cpu_s": cpu, "wall_s": dt, "tets": tds.num_finite_tets(), "vmhwm_mib": self_peak_rss_mib()})
        }
        Err(e) => {
            json!({"ok": false, "cpu_s": cpu, "wall_s": dt, "error": e.to_string(), "vmhwm_mib": self_peak_rss_mib()})
        }
    };
    println!("{v}");
    Ok(if v["ok"] == true { 0 } else { 3 })
}

fn bench_delaunay(ns: &[usize], o: &Opts) -> Result<(String, Value), String> {
    let mut md = String::from(
        "## Delaunay of N uniform random points in the unit cube\n\n\
         CPU seconds. strata: `strata_tet::delaunay`, the call only [its wall time]. TetGen: `tetgen -V -NEF -z pts.node` \
         (no output files), its own `Delaunay seconds` (clock()) [wall time of the whole process, which adds parsing the .node text]. \
         Ratio of CPU times; target ≤ 0.5.\n\n\
         | N | strata CPU s [wall] | TetGen CPU s [process wall] | ratio strata/TetGen | strata peak MiB | TetGen peak MiB | strata tets | TetGen tets | status |\n\
         |---:|---:|---:|---:|---:|---:|---:|---:|---|\n",
    );
    let mut rows = Vec::new();
    let have_tetgen = on_path("tetgen").is_some();
    for &n in ns {
        eprintln!("[delaunay] N = {n}");
        let node = o.work.join(format!("random_{n}_{}.node", o.seed));
        write_text(&node, &node_text(&random_points(n, o.seed))).map_err(|e| format!("{}: {e}", node.display()))?;
        let (mut st, mut sw, mut sr, mut tt, mut tw, mut tr) = (vec![], vec![], vec![], vec![], vec![], vec![]);
        let (mut s_tets, mut t_tets, mut status) = (None, None, Vec::<String>::new());
        for rep in 0..o.repeat {
            let m = run_measured(
                &[self_exe(), s("child-delaunay"), n.to_string(), o.seed.to_string()],
                &o.work,
                "strata_delaunay",
                o.timeout,
            );
            let j = child_json(&m);
            let ok = m.outcome == Outcome::Ok && j.as_ref().is_some_and(|j| j["ok"] == true);
            if ok {
                let j = j.unwrap_or_default();
                st.push(j["cpu_s"].as_f64());
                sw.push(j["wall_s"].as_f64());
                s_tets = j["tets"].as_u64();
                sr.push(m.max_rss_mib.or(j["vmhwm_mib"].as_f64()));
            } else {
                let err = j.and_then(|j| j["error"].as_str().map(String::from)).unwrap_or_else(|| outcome_text(&m));
                status.push(format!("strata: {err}"));
                break;
            }
            eprintln!(
                "  strata rep {rep}: {:.3} s CPU ({:.3} wall)",
                st.last().copied().flatten().unwrap_or(f64::NAN),
                sw.last().copied().flatten().unwrap_or(f64::NAN)
            );
        }
        if have_tetgen {
            for rep in 0..o.repeat {
                let m = run_measured(
                    &[
                        s("tetgen"),
                        s("-V"),
                        s("-NEF"),
                        s("-z"),
                        node.file_name().unwrap_or_default().to_string_lossy().into_owned(),
                    ],
                    &o.work,
                    "tetgen_delaunay",
                    o.timeout,
                );
                if m.outcome != Outcome::Ok {
                    status.push(format!("tetgen: {}", outcome_text(&m)));
                    break;
                }
                let log = TetgenLog::parse(&m.stdout);
                tt.push(log.seconds.get("Delaunay").copied());
                tw.push(Some(m.wall_s));
                tr.push(m.max_rss_mib);
                t_tets = log.mesh_tets;
                eprintln!(
                    "  tetgen rep {rep}: {:.3} s (wall {:.3})",
                    tt.last().copied().flatten().unwrap_or(f64::NAN),
                    m.wall_s
                );
            }
        } else {
            status.push("tetgen not installed".into());
        }
        let _ = std::fs::remove_file(&node);
        let (s_t, s_r) = fold_runs(&st, &sr);
        let (t_t, t_r) = fold_runs(&tt, &tr);
        let (t_w, _) = fold_runs(&tw, &[]);
        let (s_w, _) = fold_runs(&sw, &[]);
        let r = ratio(s_t, t_t);
        if let (Some(a), Some(b)) = (s_tets, t_tets) {
            if a != b {
                status.push(format!("tet counts differ ({a} vs {b})"));
            }
        }
        let stat = if status.is_empty() { "ok".to_string() } else { status.join("; ") };
        md.push_str(&format!(
            "| {n} | {} [{}] | {} [{}] | {} | {} | {} | {} | {} | {} |\n",
            f3(s_t),
            f3(s_w),
            f3(t_t),
            f3(t_w),
            r.map(|r| format!("{r:.2}")).unwrap_or_else(|| "–".into()),
            f0(s_r),
            f0(t_r),
            s_tets.map(|x| x.to_string()).unwrap_or_else(|| "–".into()),
            t_tets.map(|x| x.to_string()).unwrap_or_else(|| "–".into()),
            stat
        ));
        rows.push(json!({
            "n": n, "seed": o.seed,
            "strata": {"cpu_s": s_t, "cpu_runs_s": st, "wall_s": s_w, "wall_runs_s": sw, "peak_rss_mib": s_r, "tets": s_tets},
            "tetgen": {"delaunay_cpu_s": t_t, "cpu_runs_s": tt, "process_wall_s": t_w, "peak_rss_mib": t_r, "tets": t_tets},
            "ratio_strata_over_tetgen": r, "target_ratio": 0.5, "status": stat
        }));
    }
    md.push('\n');
    Ok((md, Value::Array(rows)))
}

// ---------------------------------------------------------------------------------------------
// Surface fill

/// The domain of a case: body read with strata-io (exact vertex welding), farfield box 10×.
fn load_domain(path: &Path) -> Result<(strata_mesh::SurfaceMesh, strata_mesh::SurfaceMesh), String> {
    let body = strata_io::read_surface(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let dom = body_in_box(&body, FARFIELD_K_FOR_10X, FARFIELD_DIVISIONS);
    Ok((body, dom))
}

fn stats_json(s: &TetStats, expected_volume: f64) -> Value {
    json!({
        "points": s.num_points, "tets": s.num_tets, "positive": s.num_positive, "negative": s.num_negative, "zero": s.num_zero,
        "volume": s.volume, "volume_rel_err": (s.volume - expected_volume) / expected_volume,
        "min_dihedral_deg": s.min_dihedral_deg, "max_dihedral_deg": s.max_dihedral_deg, "num_below_5deg": s.num_below_5deg,
        "num_below_5deg_all_boundary": s.num_below_5deg_all_boundary
    })
}

fn child_fill(a: &[String]) -> Result<i32, String> {
    let path = PathBuf::from(a.first().ok_or("child-fill PATH MODE")?);
    let mode = a.get(1).map(String::as_str).unwrap_or("default");
    let (_body, dom) = load_domain(&path)?;
    let params = match mode {
        "bare" => TetParams::default().with_refine(false).with_quality(false),
        _ => TetParams::default(),
    };
    let expected = -signed_volume(&dom.points, &tri_rows(&dom));
    let c0 = self_cpu_s();
    let t = Instant::now();
    let r = strata_tet::tetrahedralize_surface(&dom, &params);
    let dt = t.elapsed().as_secs_f64();
    let cpu = c0.and_then(|c0| self_cpu_s().map(|c1| c1 - c0));
    let hwm = self_peak_rss_mib();
    let v = match r {
        Ok(out) => {
            let st = tet_stats(
                &out.mesh.points,
                dom.points.len(),
                out.mesh.tets.iter().map(|t| [t[0].0, t[1].0, t[2].0, t[3].0]),
            );
            let tm = &out.timings;
            json!({
                "ok": true, "cpu_s": cpu, "wall_s": dt, "vmhwm_mib": hwm,
                "stats": stats_json(&st, expected),
                "own_min_dihedral_deg": out.min_dihedral_deg, "own_num_below_5deg": out.num_below_5deg,
                "steiner_interior": out.steiner_interior, "steiner_boundary": out.steiner_boundary, "refine_points": out.refine_points,
                "faces_present_initially": out.faces_present_initially, "faces_by_flips": out.faces_by_flips, "faces_by_cavity": out.faces_by_cavity,
                "timings_s": {"validate": tm.validate, "delaunay": tm.delaunay, "recover": tm.recover, "regions": tm.regions,
                              "refine": tm.refine, "improve": tm.improve, "total": tm.total}
            })
        }
        Err(e) => json!({"ok": false, "cpu_s": cpu, "wall_s": dt, "vmhwm_mib": hwm, "error": format!("{e} ({e:?})")}),
    };
    println!("{v}");
    Ok(if v["ok"] == true { 0 } else { 3 })
}

struct FillRow {
    tool: String,
    status: String,
    time: Option<f64>,
    wall: Option<f64>,
    rss: Option<f64>,
    stats: Option<Value>,
    extra: Value,
}

fn run_strata_fill(path: &Path, mode: &str, o: &Opts) -> FillRow {
    let (mut ts, mut rs, mut ws) = (vec![], vec![], vec![]);
    let (mut stats, mut extra, mut status) = (None, Value::Null, s("ok"));
    for rep in 0..o.repeat {
        let m = run_measured(
            &[self_exe(), s("child-fill"), path.to_string_lossy().into_owned(), s(mode)],
            &o.work,
            "strata_fill",
            o.timeout,
        );
        let j = child_json(&m);
        match (&m.outcome, &j) {
            (Outcome::Ok, Some(j)) if j["ok"] == true => {
                ts.push(j["cpu_s"].as_f64());
                ws.push(j["wall_s"].as_f64());
                rs.push(m.max_rss_mib.or(j["vmhwm_mib"].as_f64()));
                stats = Some(j["stats"].clone());
                extra = j.clone();
                eprintln!(
                    "  strata[{mode}] rep {rep}: {:.3} s CPU ({:.3} wall)",
                    j["cpu_s"].as_f64().unwrap_or(f64::NAN),
                    j["wall_s"].as_f64().unwrap_or(f64::NAN)
                );
            }
            (_, Some(j)) if j["error"].is_string() => {
                status = format!("FAILED: {}", j["error"].as_str().unwrap_or(""));
                extra = j.clone();
                break;
            }
            _ => {
                status = outcome_text(&m);
                break;
            }
        }
    }
    let (time, rss) = fold_runs(&ts, &rs);
    let (wall, _) = fold_runs(&ws, &[]);
    let tool = if mode == "bare" { "strata refine=off quality=off" } else { "strata (default TetParams)" };
    FillRow { tool: tool.into(), status, time, wall, rss, stats, extra }
}

fn run_tetgen_fill(
    dir: &Path,
    smesh: &str,
    switches: &str,
    label: &str,
    input: &[[f64; 3]],
    expected: f64,
    o: &Opts,
) -> FillRow {
    let (mut ts, mut rs, mut ws) = (vec![], vec![], vec![]);
    let (mut stats, mut extra, mut status) = (None, Value::Null, s("ok"));
    let stem = smesh.trim_end_matches(".smesh");
    for rep in 0..o.repeat {
        let m = run_measured(
            &[s("tetgen"), s(switches), s("-V"), s("-z"), s("-F"), s(smesh)],
            dir,
            "tetgen_fill",
            o.timeout,
        );
        if m.outcome != Outcome::Ok {
            status = outcome_text(&m);
            break;
        }
        let log = TetgenLog::parse(&m.stdout);
        ts.push(log.compute_seconds());
        ws.push(Some(m.wall_s));
        rs.push(m.max_rss_mib);
        extra = json!({"seconds": log.seconds, "mesh_points": log.mesh_points, "mesh_tets": log.mesh_tets});
        eprintln!(
            "  tetgen {switches} rep {rep}: {:.3} s (wall {:.3})",
            log.compute_seconds().unwrap_or(f64::NAN),
            m.wall_s
        );
        if rep == 0 {
            let parsed = std::fs::read_to_string(dir.join(format!("{stem}.1.node")))
                .map_err(|e| e.to_string())
                .and_then(|t| parse_node(&t).map_err(|e| e.to_string()))
                .and_then(|(p, first)| {
                    let e = std::fs::read_to_string(dir.join(format!("{stem}.1.ele"))).map_err(|e| e.to_string())?;
                    Ok((p, parse_ele(&e, first).map_err(|e| e.to_string())?))
                });
            match parsed {
                Ok((p, t)) => {
                    // -Y keeps the input points first, in order; checked, so the boundary
                    // count below is meaningful.
                    if p.len() < input.len() || p[..input.len()] != input[..] {
                        status = "output does not start with the input points".into();
                    }
                    stats = Some(stats_json(&tet_stats(&p, input.len(), t), expected));
                }
                Err(e) => {
                    // TetGen reports input problems (e.g. self-intersections) on stdout and
                    // may exit 0 without writing a mesh.
                    let lines: Vec<&str> = m.stdout.lines().map(str::trim).filter(|l| !l.is_empty()).collect();
                    let flagged: Vec<&str> = lines
                        .iter()
                        .copied()
                        .filter(|l| ["rror", "arning", "ntersect", "nvalid"].iter().any(|k| l.contains(k)))
                        .take(3)
                        .collect();
                    let said = if flagged.is_empty() {
                        lines.iter().rev().take(3).copied().collect::<Vec<_>>()
                    } else {
                        flagged.into_iter().rev().collect()
                    };
                    status = format!(
                        "NO MESH ({e}); tetgen said: {}",
                        said.into_iter().rev().collect::<Vec<_>>().join(" / ")
                    );
                    ts.clear();
                    break;
                }
            }
        }
        for ext in ["node", "ele", "face", "edge"] {
            let _ = std::fs::remove_file(dir.join(format!("{stem}.1.{ext}")));
        }
    }
    let (time, rss) = fold_runs(&ts, &rs);
    let (wall, _) = fold_runs(&ws, &[]);
    FillRow { tool: format!("TetGen {switches}{label}"), status, time, wall, rss, stats, extra }
}

/// Marks the label of the equal-size TetGen row.
const EQUAL_MARK: &str = "× c";

fn tets_of(r: &FillRow) -> Option<f64> {
    r.stats.as_ref().and_then(|s| s["tets"].as_f64())
}

/// TetGen `-pq1.414mY` with strata's nodal sizes scaled by one factor `c`, calibrated (tets
/// scale as `c^-3`) until its tet count is within [`EQUAL_TOL`] of `target` (strata's), then
/// measured with the usual repeats. `known`: TetGen's tet count at `c = 1`, if already run.
/// `None` without a target or when a calibration run fails.
#[allow(clippy::too_many_arguments)]
fn equal_size_row(
    dir: &Path,
    smesh: &str,
    mtr: &str,
    sizes: &[f64],
    target: Option<f64>,
    known: Option<f64>,
    input: &[[f64; 3]],
    expected: f64,
    o: &Opts,
) -> Option<FillRow> {
    let target = target.filter(|&t| t > 0.0)?;
    let once = Opts { repeat: 1, ..o.clone() };
    let write = |c: f64| {
        let scaled: Vec<f64> = sizes.iter().map(|h| h * c).collect();
        write_text(&dir.join(mtr), &mtr_text(&scaled)).is_ok()
    };
    let (mut c, mut n) = (1.0f64, known);
    for _ in 0..EQUAL_MAX_TRIALS {
        let got = match n {
            Some(x) => x,
            None => {
                if !write(c) {
                    return None;
                }
                tets_of(&run_tetgen_fill(dir, smesh, "-pq1.414mY", "", input, expected, &once))?
            }
        };
        if (got / target - 1.0).abs() <= EQUAL_TOL {
            break;
        }
        c *= (got / target).cbrt();
        n = None;
    }
    if !write(c) {
        return None;
    }
    let label = format!(" + .mtr {EQUAL_MARK} = {c:.3} (strata's sizes scaled to strata's tet count)");
    Some(run_tetgen_fill(dir, smesh, "-pq1.414mY", &label, input, expected, o))
}

fn bench_fill(cases: &[(String, PathBuf)], o: &Opts) -> Result<(String, Value), String> {
    let mut md = String::from(
        "## Surface fill: body + farfield box 10× the body's largest extent (8×8 squares per side)\n\n\
         Same surface for both: the body STL (read by strata-io, exact welding) plus an inward box; TetGen gets it as a `.smesh` \
         with one hole point per body shell (verified inside by ray parity). strata: `tetrahedralize_surface` in-process time \
         (includes its final verification), CPU seconds of the call [its wall time]. TetGen: `tetgen <switches> -V -z -F case.smesh`, \
         CPU time = its own `Total running` − `Output` seconds (clock()) [wall time of the whole process, incl. reading .smesh, writing .node/.ele]. Dihedral angles of both meshes are computed by `strata_mesh::quality::tet_dihedral_min_max`. \
         Pairings: strata default vs `-pq1.414Y` (TetGen refines for radius-edge ratio only: far fewer tets; the target ratio ≤ 1), \
         strata default vs `-pq1.414mY` + `.mtr` (TetGen gets strata's nodal sizes h_v at every input point: like for like in sizing), \
         strata default vs `-pq1.414mY` + `.mtr` × c (strata's sizes scaled by one factor c, found by a few calibration runs, until TetGen \
         makes as many tets as strata within 5 %: like for like in mesh size), \
         strata refine=off quality=off vs `-pY` (boundary only). Compare tets/s as well. \"vol err\" = relative error of Σ|tet volume| vs box − body.\n\n",
    );
    let have_tetgen = on_path("tetgen").is_some();
    let mut out = Vec::new();
    for (name, path) in cases {
        eprintln!("[fill] {name}: {}", path.display());
        md.push_str(&format!("### {name} (`{}`)\n\n", path.display()));
        let (body, dom) = match load_domain(path) {
            Ok(x) => x,
            Err(e) => {
                md.push_str(&format!("input error: {e}\n\n"));
                out.push(json!({"case": name, "error": e}));
                continue;
            }
        };
        let body_tris = tri_rows(&body);
        let expected = -signed_volume(&dom.points, &tri_rows(&dom));
        let holes = hole_points(&body);
        let dir = o.work.join(format!("fill_{name}"));
        std::fs::create_dir_all(&dir).map_err(|e| format!("{}: {e}", dir.display()))?;
        let smesh = format!("{name}.smesh");
        let hp: Vec<[f64; 3]> = holes.iter().flatten().copied().collect();
        write_text(&dir.join(&smesh), &smesh_text(&dom.points, &tri_rows(&dom), &hp)).map_err(|e| e.to_string())?;
        md.push_str(&format!(
            "body: {} points, {} triangles, {} shell(s), volume {:.6e}; domain: {} triangles, volume {:.6e}; hole points verified: {}/{}\n\n",
            body.points.len(),
            body_tris.len(),
            holes.len(),
            signed_volume(&body.points, &body_tris),
            dom.tris.len(),
            expected,
            hp.len(),
            holes.len()
        ));
        // the same sizing for TetGen: strata's nodal sizes h_v at the input points, as the
        // `.mtr` TetGen reads with -m (it interpolates them linearly inside its mesh)
        let sizes = strata_tet::refine::nodal_sizes(&dom.points, &tri_rows(&dom), &TetParams::default());
        let mtr = format!("{name}.mtr");
        write_text(&dir.join(&mtr), &mtr_text(&sizes)).map_err(|e| e.to_string())?;
        let mut rows = vec![run_strata_fill(path, "default", o)];
        if have_tetgen {
            rows.push(run_tetgen_fill(&dir, &smesh, "-pq1.414Y", "", &dom.points, expected, o));
            if o.sized {
                rows.push(run_tetgen_fill(&dir, &smesh, "-pq1.414mY", SIZED_LABEL, &dom.points, expected, o));
            }
            if o.equal {
                let target = rows[0].stats.as_ref().and_then(|s| s["tets"].as_f64());
                let known = rows.iter().find(|r| r.tool.ends_with(SIZED_LABEL)).and_then(tets_of);
                if let Some(row) = equal_size_row(&dir, &smesh, &mtr, &sizes, target, known, &dom.points, expected, o) {
                    rows.push(row);
                }
            }
        }
        if o.bare {
            rows.push(run_strata_fill(path, "bare", o));
        }
        if have_tetgen {
            rows.push(run_tetgen_fill(&dir, &smesh, "-pY", "", &dom.points, expected, o));
        } else {
            md.push_str("tetgen not installed: strata only\n\n");
        }
        let _ = std::fs::remove_file(dir.join(&smesh));
        let _ = std::fs::remove_file(dir.join(&mtr));
        let _ = std::fs::remove_dir(&dir);
        let t_of = |tool: &str| rows.iter().find(|r| r.tool.starts_with(tool)).and_then(|r| r.time);
        let r_q = ratio(t_of("strata (default"), t_of("TetGen -pq1.414Y"));
        let r_b = ratio(t_of("strata refine=off"), t_of("TetGen -pY"));
        let sized_row = rows.iter().find(|r| r.tool.ends_with(SIZED_LABEL));
        let r_m = ratio(t_of("strata (default"), sized_row.and_then(|r| r.time));
        let equal_time = rows.iter().find(|r| r.tool.contains(EQUAL_MARK)).and_then(|r| r.time);
        let r_e = ratio(t_of("strata (default"), equal_time);
        let rate = |tool: &str| {
            rows.iter().find(|r| r.tool.starts_with(tool)).and_then(|r| {
                let n = r.stats.as_ref().and_then(|s| s["tets"].as_f64())?;
                r.time.filter(|&t| t > 0.0).map(|t| n / t)
            })
        };
        let rr_q = ratio(rate("TetGen -pq1.414Y"), rate("strata (default"));
        let rr_m = ratio(rate(&format!("TetGen -pq1.414mY{SIZED_LABEL}")), rate("strata (default"));
        md.push_str("| tool | CPU s [wall] | peak MiB | points | tets | k tets/s | min dihedral ° | max dihedral ° | tets < 5° | of which all 4 vertices on the surface | vol err | status |\n|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---|\n");
        for r in &rows {
            let g = |k: &str| r.stats.as_ref().map(|s| s[k].clone()).unwrap_or(Value::Null);
            md.push_str(&format!(
                "| {} | {} [{}] | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |\n",
                r.tool,
                f3(r.time),
                f3(r.wall),
                f0(r.rss),
                g("points").as_u64().map(|x| x.to_string()).unwrap_or_else(|| "–".into()),
                g("tets").as_u64().map(|x| x.to_string()).unwrap_or_else(|| "–".into()),
                f0(g("tets").as_f64().and_then(|n| r.time.map(|t| n / t / 1e3))),
                g("min_dihedral_deg").as_f64().map(|x| format!("{x:.2}")).unwrap_or_else(|| "–".into()),
                g("max_dihedral_deg").as_f64().map(|x| format!("{x:.2}")).unwrap_or_else(|| "–".into()),
                g("num_below_5deg").as_u64().map(|x| x.to_string()).unwrap_or_else(|| "–".into()),
                g("num_below_5deg_all_boundary").as_u64().map(|x| x.to_string()).unwrap_or_else(|| "–".into()),
                g("volume_rel_err").as_f64().map(|x| format!("{x:.1e}")).unwrap_or_else(|| "–".into()),
                r.status.replace('|', "/")
            ));
        }
        let f2 = |x: Option<f64>| x.map(|r| format!("{r:.2}")).unwrap_or_else(|| "–".into());
        md.push_str(&format!(
            "\nCPU-time ratios: strata default / TetGen -pq1.414Y: **{}** (target ≤ 1; different sizing); \
             strata default / TetGen -pq1.414mY with strata's sizes: **{}** (same sizing); \
             strata default / TetGen -pq1.414mY with strata's sizes scaled to strata's tet count: **{}** (same mesh size); \
             strata refine=off / TetGen -pY: **{}** (boundary only). \
             Throughput ratios (TetGen tets/s ÷ strata tets/s): vs -pq1.414Y {}, vs -pq1.414mY {}\n",
            f2(r_q),
            f2(r_m),
            f2(r_e),
            f2(r_b),
            f2(rr_q),
            f2(rr_m)
        ));
        if let Some(r) = rows.iter().find(|r| r.tool.starts_with("strata (default")) {
            if let Some(tm) = r.extra.get("timings_s") {
                md.push_str(&format!(
                    "strata default stages (wall s, last run): validate {} · delaunay {} · recover {} · regions {} · refine {} · improve {} · total {}; steiner interior {}, refine points {}\n",
                    f3(tm["validate"].as_f64()),
                    f3(tm["delaunay"].as_f64()),
                    f3(tm["recover"].as_f64()),
                    f3(tm["regions"].as_f64()),
                    f3(tm["refine"].as_f64()),
                    f3(tm["improve"].as_f64()),
                    f3(tm["total"].as_f64()),
                    r.extra["steiner_interior"],
                    r.extra["refine_points"]
                ));
            }
        }
        md.push('\n');
        out.push(json!({
            "case": name, "path": path.display().to_string(),
            "body_triangles": body_tris.len(), "domain_triangles": dom.tris.len(), "shells": holes.len(),
            "hole_points": hp, "expected_volume": expected,
            "ratio_strata_over_tetgen_pq1414Y": r_q, "ratio_strata_bare_over_tetgen_pY": r_b,
            "ratio_strata_over_tetgen_pq1414mY_same_sizes": r_m,
            "ratio_strata_over_tetgen_pq1414mY_same_tet_count": r_e,
            "throughput_ratio_tetgen_pq1414Y_over_strata": rr_q, "throughput_ratio_tetgen_pq1414mY_over_strata": rr_m,
            "rows": rows.iter().map(|r| json!({"tool": r.tool, "status": r.status, "wall_s": r.wall,
                "cpu_s": r.time, "peak_rss_mib": r.rss, "stats": r.stats, "details": r.extra})).collect::<Vec<_>>()
        }));
    }
    Ok((md, Value::Array(out)))
}
