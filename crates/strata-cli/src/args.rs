//! Command-line arguments (clap derive). The flags are the public contract of
//! architecture.md §4: add, don't rename.

use std::path::PathBuf;

use clap::{Args, Parser, Subcommand};

/// strata: hybrid prism/tetrahedral meshes for viscous CFD.
#[derive(Parser, Debug)]
#[command(name = "strata", version, about, long_about = None)]
pub struct Cli {
    /// The command.
    #[command(subcommand)]
    pub command: Command,
}

/// The subcommands.
#[derive(Subcommand, Debug)]
pub enum Command {
    /// Boundary layers, farfield and tetrahedral fill: the whole mesh.
    Mesh(MeshArgs),
    /// Boundary layers only (prisms, pyramids, tets), optionally writing the cap surface.
    Layers(LayersArgs),
    /// Fill a closed surface with tetrahedra, keeping every boundary triangle exactly.
    Tet(TetArgs),
    /// Validity, conformity and quality of a surface or volume mesh (exit 1 when invalid).
    Check(CheckArgs),
    /// Counts, patches, bounding box and the closed/manifold/orientation/self-intersection verdict.
    Info(InfoArgs),
    /// Feature-preserving isotropic remeshing of a surface's walls (farfield patches kept),
    /// with the Hausdorff distance to the input.
    Remesh(RemeshArgs),
}

/// Boundary-layer flags shared by `mesh` and `layers`.
#[derive(Args, Debug, Clone, Default)]
pub struct LayerFlags {
    /// First layer height h0 (input units); derived from the surface when absent.
    #[arg(long = "first-height", value_name = "H", allow_hyphen_values = true)]
    pub first_height: Option<f64>,
    /// Target y+ of the first cell: the first height comes from Schlichting's flat-plate skin
    /// friction at --reynolds and --ref-length (instead of --first-height).
    #[arg(long, value_name = "Y", allow_hyphen_values = true)]
    pub yplus: Option<f64>,
    /// Reynolds number U L / ν at the reference length (with --yplus).
    #[arg(long, value_name = "RE", allow_hyphen_values = true)]
    pub reynolds: Option<f64>,
    /// Reference length L in input units, e.g. the mean aerodynamic chord (with --yplus).
    #[arg(long = "ref-length", value_name = "L", allow_hyphen_values = true)]
    pub ref_length: Option<f64>,
    /// Total stack thickness (input units): picks the layer count that reaches it, or the growth
    /// when --layers is given too.
    #[arg(long = "total-thickness", value_name = "T", allow_hyphen_values = true)]
    pub total_thickness: Option<f64>,
    /// Geometric growth ratio μ (≥ 1).
    #[arg(long, value_name = "R", allow_hyphen_values = true)]
    pub growth: Option<f64>,
    /// Number of layers n_l (≥ 1).
    #[arg(long, value_name = "N")]
    pub layers: Option<u32>,
    /// Gap fraction ε1 in [0, 0.5]: share of a narrow gap the layers may fill from each side.
    #[arg(long = "gap-fraction", value_name = "E", allow_hyphen_values = true)]
    pub gap_fraction: Option<f64>,
    /// Isotropic transition ratio: a column whose next layer height would exceed this many
    /// times the local front spacing marches with that height instead (default 1; `inf`
    /// disables the rule).
    #[arg(long = "transition-ratio", value_name = "T", allow_hyphen_values = true)]
    pub transition_ratio: Option<f64>,
    /// Multi-normals at sharp convex ridges and corners: several columns per wall node, with
    /// fan cells between them (`on` or `off`; default: the library's).
    #[arg(long, value_name = "on|off")]
    pub fans: Option<Switch>,
    /// Stop a column at the isotropic transition instead of capping its growth there.
    #[arg(long = "transition-stop")]
    pub transition_stop: bool,
    /// Patches that are viscous walls (comma-separated names; default: every patch that is not
    /// symmetry or farfield).
    #[arg(long, value_delimiter = ',', value_name = "P,..")]
    pub wall: Vec<String>,
    /// Patches that are symmetry planes (comma-separated names).
    #[arg(long, value_delimiter = ',', value_name = "P,..")]
    pub symmetry: Vec<String>,
    /// Patches that are farfield (comma-separated names), besides those named `farfield` and
    /// those of a shell that encloses the others.
    #[arg(long = "farfield-patch", value_delimiter = ',', value_name = "P,..")]
    pub farfield_patch: Vec<String>,
    /// A half model open on this plane (x=V, y=V, z=V, or a,b,c,d for a·x+b·y+c·z+d = 0):
    /// strata closes it with a symmetry patch and a half farfield box cut at the plane.
    #[arg(long = "symmetry-plane", value_name = "y=V|a,b,c,d", allow_hyphen_values = true)]
    pub symmetry_plane: Option<String>,
    /// Remesh the walls first (isotropic triangles of edge length H, projected onto the input;
    /// sharp edges, patch borders and corners kept; farfield and symmetry patches unchanged).
    /// Without H: equilateral triangles of the walls' area, as many as the input has.
    #[arg(long, value_name = "H", num_args = 0..=1)]
    pub remesh: Option<Option<f64>>,
}

/// An on/off flag value.
#[derive(clap::ValueEnum, Debug, Clone, Copy, PartialEq, Eq)]
pub enum Switch {
    /// Enabled.
    On,
    /// Disabled.
    Off,
}

impl Switch {
    /// Whether the switch is on.
    pub fn is_on(self) -> bool {
        self == Switch::On
    }
}

/// Output flags shared by the writing commands.
#[derive(Args, Debug, Clone, Default)]
pub struct OutputFlags {
    /// Output mesh; the extension picks the format (.vtu .vtk .msh .su2 .ugrid, .cgns when built
    /// with the `cgns` feature), or an OpenFOAM polyMesh directory when the path ends in
    /// `polyMesh` (e.g. case/constant/polyMesh).
    #[arg(short = 'o', long = "output", value_name = "OUTPUT")]
    pub output: PathBuf,
    /// MSH version for .msh output: 4.1 (default) or 2.2.
    #[arg(long = "msh-version", value_name = "V")]
    pub msh_version: Option<String>,
    /// Write a JSON report here.
    #[arg(long, value_name = "FILE")]
    pub report: Option<PathBuf>,
    /// Worker threads (default: all cores). The output does not depend on it.
    #[arg(long, value_name = "N")]
    pub threads: Option<usize>,
    /// No progress output.
    #[arg(long)]
    pub quiet: bool,
    /// Write VTU files to look at into this directory: on failure, the input or fill surface
    /// with the faulty triangles in a patch `fault`, the region around them, the layer mesh;
    /// after layers, the nodes where they stopped for a reason of their own (`seeds.vtu`).
    #[arg(long, value_name = "DIR")]
    pub debug: Option<PathBuf>,
    /// Write the figures here as SVG: histograms of prism ρ, prism skewness, tet dihedral
    /// angles and layers per node, a cut view of the cells and a coverage map of the layers.
    #[arg(long, value_name = "DIR")]
    pub plots: Option<PathBuf>,
    /// The plane of the cut view: x=V, y=V or z=V (default: y through the walls' centre).
    #[arg(long, value_name = "PLANE")]
    pub cut: Option<String>,
    /// Write one self-contained HTML page with the report's tables and the figures.
    #[arg(long, value_name = "FILE")]
    pub html: Option<PathBuf>,
}

/// `strata mesh`.
#[derive(Args, Debug)]
pub struct MeshArgs {
    /// Input surface (STL, OBJ, MSH, VTK, VTU).
    pub input: PathBuf,
    /// Output and report flags.
    #[command(flatten)]
    pub out: OutputFlags,
    /// Layer flags.
    #[command(flatten)]
    pub layers: LayerFlags,
    /// Farfield to build when the input has none: box:K (default box:5) or sphere:K.
    #[arg(long, value_name = "box:K|sphere:K")]
    pub farfield: Option<String>,
    /// Growth ratio of the tetrahedra sizes away from the boundary.
    #[arg(long = "size-growth", value_name = "G", allow_hyphen_values = true)]
    pub size_growth: Option<f64>,
    /// Most interior Steiner points the boundary recovery may add (default: a tenth of the
    /// triangles plus 100); never any on the boundary.
    #[arg(long = "max-steiner", value_name = "N")]
    pub max_steiner: Option<usize>,
    /// Refinement region (repeatable): box,X0,Y0,Z0,X1,Y1,Z1,H | sphere,CX,CY,CZ,R,H |
    /// cylinder,X0,Y0,Z0,X1,Y1,Z1,R,H | cone,X0,Y0,Z0,X1,Y1,Z1,R0,R1,H; tets of edge length H
    /// inside, graded at --size-growth outside.
    #[arg(long, value_name = "SHAPE,..,H", allow_hyphen_values = true)]
    pub refine: Vec<String>,
    /// A cone behind every body along the flow: AXIS (+x -x +y -y +z -z), LENGTH beyond the body
    /// (input units), HALF_ANGLE (degrees); e.g. +x,10,10.
    #[arg(long, value_name = "AXIS,LENGTH,HALF_ANGLE", allow_hyphen_values = true)]
    pub wake: Option<String>,
    /// Edge length in the wake (default: the mean edge of the bodies' surfaces).
    #[arg(long = "wake-size", value_name = "H", allow_hyphen_values = true)]
    pub wake_size: Option<f64>,
    /// Case file (TOML) with the same keys as the flags; flags win.
    #[arg(long, value_name = "case.toml")]
    pub config: Option<PathBuf>,
    /// Per-patch layer settings, from the case file's `[patch."NAME"]` sections.
    #[arg(skip)]
    pub patch_rules: Vec<strata::patches::PatchRule>,
}

/// `strata layers`.
#[derive(Args, Debug)]
pub struct LayersArgs {
    /// Input surface.
    pub input: PathBuf,
    /// Output and report flags.
    #[command(flatten)]
    pub out: OutputFlags,
    /// Layer flags.
    #[command(flatten)]
    pub layers: LayerFlags,
    /// Also write the cap surface (the boundary of the rest of the domain) here (.stl, .vtu, .msh).
    #[arg(long, value_name = "cap.stl")]
    pub cap: Option<PathBuf>,
}

/// `strata tet`.
#[derive(Args, Debug)]
pub struct TetArgs {
    /// Closed surface to fill: the region inside it, or between an enclosing shell and the
    /// shells it holds; with --farfield, the region around it.
    pub surface: PathBuf,
    /// Output and report flags.
    #[command(flatten)]
    pub out: OutputFlags,
    /// Growth ratio of the tetrahedra sizes away from the boundary (default 1.2).
    #[arg(long = "size-growth", value_name = "G", allow_hyphen_values = true)]
    pub size_growth: Option<f64>,
    /// Most interior Steiner points the boundary recovery may add (default: a tenth of the
    /// triangles plus 100); never any on the boundary.
    #[arg(long = "max-steiner", value_name = "N")]
    pub max_steiner: Option<usize>,
    /// Refinement region (repeatable), as for `strata mesh`.
    #[arg(long, value_name = "SHAPE,..,H", allow_hyphen_values = true)]
    pub refine: Vec<String>,
    /// Put a farfield box:K / sphere:K around the surface first (for a body surface).
    #[arg(long, value_name = "box:K|sphere:K")]
    pub farfield: Option<String>,
    /// Patches that are farfield (comma-separated names), besides those named `farfield` and
    /// those of a shell that encloses the others.
    #[arg(long = "farfield-patch", value_delimiter = ',', value_name = "P,..")]
    pub farfield_patch: Vec<String>,
}

/// `strata remesh`.
#[derive(Args, Debug)]
pub struct RemeshArgs {
    /// Input surface (STL, OBJ, MSH, VTK, VTU).
    pub input: PathBuf,
    /// Output and report flags (the output is a surface: .stl, .obj, .vtu, .vtk, .msh).
    #[command(flatten)]
    pub out: OutputFlags,
    /// Target edge length H (input units); default: equilateral triangles of the walls' area,
    /// as many as the input has.
    #[arg(long, value_name = "H", allow_hyphen_values = true)]
    pub size: Option<f64>,
    /// Patches that are farfield (kept as they are), besides those named `farfield` and those
    /// of a shell that encloses the others.
    #[arg(long = "farfield-patch", value_delimiter = ',', value_name = "P,..")]
    pub farfield_patch: Vec<String>,
}

/// `strata check`.
#[derive(Args, Debug)]
pub struct CheckArgs {
    /// Surface or volume mesh in any readable format.
    pub mesh: PathBuf,
    /// Print the report as JSON.
    #[arg(long)]
    pub json: bool,
}

/// `strata info`.
#[derive(Args, Debug)]
pub struct InfoArgs {
    /// Surface or volume mesh in any readable format.
    pub file: PathBuf,
    /// Print as JSON.
    #[arg(long)]
    pub json: bool,
}
