//! `--plots`, `--cut` and `--html`: the figures are written, hold what they show, and the page
//! renders in a real browser (headless Chromium, when installed).

use std::path::Path;
use std::process::Command;

use strata::mesh::shapes::box_surface;

use crate::support::run;

/// A sharp box (8 corners, 12 ridges) to mesh.
fn sharp_box(dir: &Path) -> std::path::PathBuf {
    let p = dir.join("box.stl");
    strata_io::write_surface(&p, &box_surface([0.0; 3], [1.0, 0.6, 0.4], 6), &Default::default()).unwrap();
    p
}

fn read(p: &Path) -> String {
    std::fs::read_to_string(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

const FIGURES: [&str; 6] = ["prism_rho", "prism_skewness", "tet_dihedral", "layers_per_node", "cut", "coverage"];

#[test]
fn mesh_writes_every_figure_and_a_page_that_holds_them() {
    let d = tempfile::tempdir().unwrap();
    let input = sharp_box(d.path());
    let (out, plots, page) = (d.path().join("m.vtu"), d.path().join("plots"), d.path().join("r.html"));
    let args = [
        "mesh",
        input.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
        "--first-height",
        "2e-3",
        "--layers",
        "8",
        "--quiet",
        "--plots",
        plots.to_str().unwrap(),
        "--cut",
        "z=0.2",
        "--html",
        page.to_str().unwrap(),
    ];
    run(&args).unwrap();
    // the mesh carries the layers and stop reason of every wall point
    let vtu = std::fs::read(&out).unwrap();
    let head = String::from_utf8_lossy(&vtu[..vtu.len().min(4096)]);
    assert!(head.contains("<PointData>") && head.contains("Name=\"layers\"") && head.contains("Name=\"stop_reason\""));
    for f in FIGURES {
        let svg = read(&plots.join(format!("{f}.svg")));
        assert!(svg.starts_with("<svg ") && svg.trim_end().ends_with("</svg>"), "{f}");
    }
    // the cut at z = 0.2 crosses the layers around the box and the tets beyond them
    let cut = read(&plots.join("cut.svg"));
    assert!(cut.contains("cut z=0.2") && cut.contains("#4575b4") && cut.contains("#fee090"));
    assert!(!cut.contains("prisms 0,") && !cut.contains("tetrahedra 0 "));
    let html = read(&page);
    for f in FIGURES {
        assert!(html.contains(&format!("<figure id=\"fig-{f}\">")), "{f} missing from the page");
    }
    assert!(html.contains("<h2>layers by feature</h2>") && html.contains("<th>corner</th><td>8</td>"));
    // a bad plane is refused before any output
    let bad = d.path().join("bad.vtu");
    let mut a = args.to_vec();
    a[3] = bad.to_str().unwrap();
    a[12] = "w=1";
    assert!(run(&a).is_err());
    assert!(!bad.exists());
    render_in_chromium(&page);
}

/// Headless Chromium loads the page: its DOM has every figure as an SVG element, and a
/// screenshot is drawn.
fn render_in_chromium(page: &Path) {
    let Some(chromium) = ["/usr/bin/chromium", "/usr/bin/chromium-browser"].into_iter().find(|p| Path::new(p).exists())
    else {
        eprintln!("SKIPPED: headless Chromium not found (Debian package chromium)");
        return;
    };
    let profile = tempfile::tempdir().unwrap();
    let shot = page.with_extension("png");
    let common = [
        "--headless",
        "--no-sandbox",
        "--disable-gpu",
        "--disable-quic",
        "--no-first-run",
        "--disable-background-networking",
        "--disable-component-update",
        "--disable-sync",
    ];
    let url = format!("file://{}", page.display());
    let dom = Command::new(chromium)
        .args(common)
        .arg(format!("--user-data-dir={}", profile.path().display()))
        .args(["--dump-dom", &url])
        .output()
        .expect("chromium runs");
    let dom = String::from_utf8_lossy(&dom.stdout);
    for f in FIGURES {
        assert!(dom.contains(&format!("<figure id=\"fig-{f}\">")), "{f} not in the rendered DOM");
    }
    assert!(dom.matches("<svg").count() >= FIGURES.len());
    let status = Command::new(chromium)
        .args(common)
        .arg(format!("--user-data-dir={}", profile.path().display()))
        .args([&format!("--screenshot={}", shot.display()), "--window-size=1400,2400", &url])
        .output()
        .expect("chromium runs");
    assert!(status.status.success(), "{}", String::from_utf8_lossy(&status.stderr));
    let png = std::fs::read(&shot).expect("screenshot written");
    assert!(png.starts_with(b"\x89PNG") && png.len() > 10_000, "screenshot of {} bytes", png.len());
}

#[test]
fn layers_writes_the_figures_of_the_layers() {
    let d = tempfile::tempdir().unwrap();
    let input = sharp_box(d.path());
    let (out, plots) = (d.path().join("l.vtu"), d.path().join("plots"));
    let args = [
        "layers",
        input.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
        "--first-height",
        "2e-3",
        "--layers",
        "6",
        "--quiet",
        "--plots",
        plots.to_str().unwrap(),
    ];
    run(&args).unwrap();
    // the layers alone have no tets: no dihedral figure
    assert!(!plots.join("tet_dihedral.svg").exists());
    for f in ["prism_rho", "layers_per_node", "cut", "coverage"] {
        assert!(plots.join(format!("{f}.svg")).exists(), "{f}");
    }
    let hist = read(&plots.join("layers_per_node.svg"));
    assert!(hist.contains("full: 6"));
}

/// Progress: without a terminal, timestamped stage lines on stderr (layers, the fill's phases,
/// check, write); with `--quiet`, nothing; the mesh is the same either way.
#[test]
fn progress_lines_without_a_terminal_and_silence_with_quiet() {
    let d = tempfile::tempdir().unwrap();
    let input = sharp_box(d.path());
    let exe = env!("CARGO_BIN_EXE_strata");
    let run_exe = |out: &Path, quiet: bool| {
        let mut c = Command::new(exe);
        c.args([
            "mesh",
            input.to_str().unwrap(),
            "-o",
            out.to_str().unwrap(),
            "--first-height",
            "2e-3",
            "--layers",
            "5",
        ]);
        if quiet {
            c.arg("--quiet");
        }
        let o = c.output().unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        String::from_utf8_lossy(&o.stderr).to_string()
    };
    let (a, b) = (d.path().join("a.vtu"), d.path().join("b.vtu"));
    let loud = run_exe(&a, false);
    for stage in ["] read", "] layers", "] fill: Delaunay", "] fill: recovery", "] check", "] write"] {
        assert!(loud.contains(stage), "no {stage:?} line in:\n{loud}");
    }
    assert!(loud.lines().filter(|l| l.starts_with("strata: [")).all(|l| l.contains(" s] ")), "{loud}");
    assert_eq!(run_exe(&b, true), "");
    assert_eq!(std::fs::read(&a).unwrap(), std::fs::read(&b).unwrap());
}
