//! Pictures of what was made (`--plots DIR`, `--html FILE`): quality histograms with the
//! paper's thresholds, a cut view of the cells, and a coverage map of the layers, as SVG
//! strings; [`html::report_page`] puts them and the report's tables in one page.
//!
//! The SVG is written here directly ([`svg`]) rather than through a plotting crate: the
//! figures are bars, polygons and text, and a hand-written writer keeps them byte-identical
//! for the same mesh and free of font libraries (SVG text is rendered by the viewer).

pub mod coverage;
pub mod cut;
pub mod histogram;
pub mod html;
pub mod svg;

use strata_layers::LayerOutput;
use strata_mesh::quality::{QualitySummary, RHO_LOW, SKEWNESS_POOR};
use strata_mesh::{SurfaceMesh, VolumeMesh};

pub use cut::Cut;

/// The removal threshold of prism corners (algorithms.md §5.4): ρ below it stops the node.
pub const RHO_REMOVAL: f64 = 0.1;
/// Tet dihedral angles below this (degrees) are counted in the report.
pub const TET_DIHEDRAL_POOR_DEG: f64 = 5.0;

/// One figure: a file stem (`prism_rho` → `prism_rho.svg`), a caption and the SVG.
#[derive(Clone, Debug, PartialEq)]
pub struct Figure {
    /// File stem.
    pub name: &'static str,
    /// One-line caption.
    pub caption: String,
    /// The SVG document.
    pub svg: String,
}

/// What the figures are drawn from.
pub struct FigureInput<'a> {
    /// The mesh written (layers alone, or the whole hybrid mesh).
    pub mesh: &'a VolumeMesh,
    /// Its quality summary.
    pub quality: &'a QualitySummary,
    /// The layer stage's output, for the coverage map and the layers histogram.
    pub layers: Option<&'a LayerOutput>,
    /// The surface the layers were marched on, with its wall mask.
    pub surface: &'a SurfaceMesh,
    /// Per patch of `surface`: a wall.
    pub walls: &'a [bool],
    /// The cutting plane; `None`: `y =` the centre of the walls.
    pub cut: Option<Cut>,
}

/// Every figure of `f`, in a fixed order: prism ρ, prism skewness, tet dihedral minimum,
/// layers per node, the cut view and the coverage map (those without data left out).
pub fn figures(f: &FigureInput) -> Vec<Figure> {
    let q = f.quality;
    let mut out = Vec::new();
    let mut hist = |name: &'static str, caption: String, plot: histogram::HistogramPlot| {
        out.push(Figure { name, caption, svg: histogram::histogram_svg(&plot) });
    };
    if q.prism.count > 0 {
        let th = [(RHO_REMOVAL, format!("removal {RHO_REMOVAL}")), (RHO_LOW, format!("ρ < {RHO_LOW}: paper's share"))];
        hist(
            "prism_rho",
            format!("prism scaled aspect ratio ρ: {:.3} % below {RHO_LOW}", 100.0 * q.prism_rho_low_fraction),
            histogram::HistogramPlot {
                title: "prism scaled aspect ratio",
                x_label: "ρ",
                lo: q.prism_rho.histogram.lo,
                hi: q.prism_rho.histogram.hi,
                counts: &q.prism_rho.histogram.counts,
                thresholds: &th,
            },
        );
        let th = [(SKEWNESS_POOR, format!("> {SKEWNESS_POOR}: poor"))];
        let sk = &q.prism.skewness.histogram;
        hist(
            "prism_skewness",
            format!("prism equiangle skewness: {:.3} % above {SKEWNESS_POOR}", 100.0 * q.prism_skew_poor_fraction),
            histogram::HistogramPlot {
                title: "prism equiangle skewness",
                x_label: "equiangle skewness",
                lo: sk.lo,
                hi: sk.hi,
                counts: &sk.counts,
                thresholds: &th,
            },
        );
    }
    if q.tet.count > 0 {
        let th = [(TET_DIHEDRAL_POOR_DEG, format!("{TET_DIHEDRAL_POOR_DEG}°"))];
        let d = &q.tet_dihedral_min_deg;
        hist(
            "tet_dihedral",
            format!("smallest dihedral angle per tetrahedron: min {:.2}°, mean {:.1}°", d.min, d.mean()),
            histogram::HistogramPlot {
                title: "tetrahedron minimum dihedral angle",
                x_label: "degrees",
                lo: d.histogram.lo,
                hi: d.histogram.hi,
                counts: &d.histogram.counts,
                thresholds: &th,
            },
        );
    }
    if let Some(l) = f.layers {
        let full = l.params_used.num_layers;
        let mut counts = vec![0u64; full as usize + 1];
        for &n in &l.node_layers {
            counts[(n.min(full)) as usize] += 1;
        }
        let th = [(full as f64 + 0.5, format!("full: {full}"))];
        hist(
            "layers_per_node",
            format!("layers per wall node: {:.2} % at the full {full}", 100.0 * l.stats.full_layer_fraction),
            histogram::HistogramPlot {
                title: "layers per wall node",
                x_label: "layers",
                lo: -0.5,
                hi: full as f64 + 0.5,
                counts: &counts,
                thresholds: &th,
            },
        );
    }
    let cut = f.cut.or_else(|| Cut::through_walls(f.mesh));
    if let Some(c) = cut {
        if let Some(svg) = cut::cut_svg(f.mesh, c) {
            out.push(Figure { name: "cut", caption: format!("cells cut by the plane {}", c.label()), svg });
        }
    }
    if let Some(l) = f.layers {
        let mut vertex_layers = vec![None; f.surface.points.len()];
        for (n, &v) in l.node_vertex.iter().enumerate() {
            if let Some(x) = vertex_layers.get_mut(v.idx()) {
                *x = Some(l.node_layers[n]);
            }
        }
        let seeds: Vec<[f64; 3]> = crate::pipeline::layer_seeds(l).iter().map(|s| s.point).collect();
        let cov = coverage::Coverage {
            surface: f.surface,
            walls: f.walls,
            vertex_layers: &vertex_layers,
            full: l.params_used.num_layers,
            seeds: &seeds,
        };
        if let Some(svg) = coverage::coverage_svg(&cov) {
            out.push(Figure {
                name: "coverage",
                caption: format!("layers reached on the wall, {} seeds", seeds.len()),
                svg,
            });
        }
    }
    out
}
