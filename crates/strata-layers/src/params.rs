//! User parameters of the boundary-layer generator, their validation and the defaults derived
//! from the surface.
//!
//! The three user parameters of Ye et al. 2020 (*Adv. Aerodyn.* 2:17, §4.3) are the first-layer
//! height `h0`, the growth ratio `μ` and the maximum layer count `n_l`; `ε1` is the gap fraction
//! of the gap rule (algorithms.md §4.4). Everything else is a tuning knob with a documented
//! default ([`LayerTuning`]).

use strata_mesh::progress::Progress;
use strata_mesh::SurfaceMesh;

use crate::error::LayerError;

/// User parameters (CLI flags `--first-height`, `--growth`, `--layers`, `--gap-fraction`).
#[derive(Clone, Debug, PartialEq)]
pub struct LayerParams {
    /// First-layer height `h0` in surface units. `None`: derived from the surface, see
    /// [`LayerParams::resolve`].
    pub first_height: Option<f64>,
    /// Geometric growth ratio `μ ≥ 1` (default 1.2).
    pub growth: f64,
    /// Maximum number of layers `n_l ≥ 1` (default 20).
    pub num_layers: u32,
    /// Gap fraction `ε1 ∈ [0, 0.5]` (default 0.5): in a gap of width `d_G < 2 l_i` the stack
    /// plus one top layer is scaled to `ε1 · d_G` (algorithms.md §4.4; the extra top layer
    /// keeps facing stacks two top-layer heights apart at ε1 = 0.5, see [`crate::gaps`]).
    pub gap_fraction: f64,
    /// Isotropic transition: a node stops when its next layer height exceeds
    /// `transition_ratio ×` the local front spacing (mean incident front edge length).
    /// Default 1; `f64::INFINITY` disables the rule.
    pub transition_ratio: f64,
    /// Tuning knobs with defaults.
    pub tuning: LayerTuning,
    /// Called at the start of every layer (`"layers"`, layers done, layers asked for).
    pub progress: Progress,
    /// Per surface vertex: its first-layer height, replacing `h0` there (per-patch settings;
    /// the gap rule may still lower it). Empty: `h0` everywhere.
    pub vertex_first_height: Vec<f64>,
    /// Per surface vertex: its growth ratio, replacing `growth` there (per-patch settings).
    /// Empty: `growth` everywhere.
    pub vertex_growth: Vec<f64>,
}

impl Default for LayerParams {
    fn default() -> Self {
        Self {
            first_height: None,
            growth: 1.2,
            num_layers: 20,
            gap_fraction: 0.5,
            transition_ratio: 1.0,
            tuning: LayerTuning::default(),
            progress: Progress::default(),
            vertex_first_height: Vec::new(),
            vertex_growth: Vec::new(),
        }
    }
}

/// Thresholds of the method; the defaults follow algorithms.md §1–§5.
#[derive(Clone, Debug, PartialEq)]
pub struct LayerTuning {
    /// A node is flat when all its manifold normals are within this angle (deg; paper: 5°).
    pub flat_angle_deg: f64,
    /// Tolerance δ of the convex/concave classification by the signed fluid angle (deg).
    pub class_tolerance_deg: f64,
    /// Strategy I grouping angle (deg; paper: 25°).
    pub group_angle_deg: f64,
    /// Hill-climbing early exit: stop trying strategies once `Q(d)` is below this (deg; paper 30°).
    pub early_exit_deg: f64,
    /// Visibility margin γ_min (deg): every manifold face needs `d·n ≥ sin γ_min`.
    pub visibility_margin_deg: f64,
    /// Clamp range of the corner factor α (algorithms.md §4.2).
    pub alpha_min: f64,
    /// Upper clamp of α.
    pub alpha_max: f64,
    /// Jacobi iterations of the weighted Laplacian direction smoothing (0 disables).
    pub direction_smoothing_iters: u32,
    /// Relaxation ω of the direction smoothing.
    pub direction_smoothing_weight: f64,
    /// Exponent e of the smoothing weights `k^{±e}` (paper: 2).
    pub direction_smoothing_exponent: f64,
    /// Warm start of the directions: a node keeps its previous layer's (smoothed) direction
    /// while it is visible and its `Q` is at most this many degrees worse than the fresh
    /// direction's, so the smoothing accumulates over the layers (0 disables).
    pub warm_start_deg: f64,
    /// Largest angle (deg) between a smoothed direction and a manifold normal (a direction that
    /// starts more tilted may stay so); bounds the drift of unanchored Laplacian smoothing.
    /// 70° by default: the columns next to a concave edge must fan out from the edge's own,
    /// which is tilted by half the edge's turn from either face (56° at the 67° wing–fuselage
    /// junction of an airliner), so the bound has to lie above that (the layers matrix
    /// in `crates/strata-bench/README.md` compares 50° and 70°).
    pub smoothing_max_angle_deg: f64,
    /// Jacobi iterations of the log-α distance smoothing.
    pub distance_smoothing_iters: u32,
    /// What a node does whose next layer would be thicker than `transition_ratio ×` its
    /// front spacing: `false` (the default) marches it with that height instead (its
    /// growth capped at the isotropic transition, see [`crate::distances`]); `true` stops it
    /// with [`crate::StopReason::Transition`] (the paper's reading).
    pub transition_stops: bool,
    /// Elements whose relative node-wise ρ (ρ(p) divided by the shape of the element's bottom
    /// face, so that poor input triangles do not stop their columns) falls below this stop
    /// their worst node (paper: 0.1 on plain ρ). At a node whose direction before smoothing
    /// has a visibility sine `v` below `2 × quality_stop` the threshold is `v / 2` (the wall
    /// there admits no less oblique lateral edge).
    pub quality_stop: f64,
    /// Proximity: a new front point must stay `proximity_factor × h` away from every
    /// non-incident front face.
    pub proximity_factor: f64,
    /// Lower bound of the gap factor `D_i` of Algorithm 2.
    pub gap_min_factor: f64,
    /// Upper bound of rebuild passes per layer (each pass only stops nodes, so it terminates
    /// anyway; this is a budget).
    pub max_rebuild_passes: u32,
    /// Step of the direction smoothing's near-concave iterations (those after its first 10)
    /// relative to `direction_smoothing_weight`, capped at relaxation 1; the iteration count
    /// of that phase is divided by it (the Jacobi fixed point does not depend on the step).
    /// 1 runs them with the global relaxation; values below 1 (or NaN) count as 1.
    pub near_concave_smoothing_step: f64,
    /// Step of the direction smoothing's global iterations (its first 10) relative to
    /// `direction_smoothing_weight`, capped at relaxation 1; their count is divided by it
    /// (rounded): with ω 0.5, 1.6 runs 6 iterations of relaxation 0.8 in place of 10 of 0.5,
    /// the same low-pass filter within about 1 % per mode (`smooth.rs`).
    /// 1 (the default) runs the plain iterations; values below 1 (or NaN) count as 1.
    pub global_smoothing_step: f64,
    /// Full direction smoothing every this many layers (layers 1, 1 + P, 1 + 2P, ...; 1
    /// smooths every layer). In the layers between, each node's fresh direction takes the
    /// change the last full smoothing made to its direction, when that stays visible with the
    /// smoothing's floor, and then `direction_smoothing_repair_iters` global iterations run
    /// from there ([`crate::smooth::reuse_smoothing`]). 0 counts as 1.
    pub direction_smoothing_period: u32,
    /// Global smoothing iterations of the layers between two full smoothings (at most 10).
    pub direction_smoothing_repair_iters: u32,
    /// Squeezing before a collision stop ([`crate::squeeze`]): a node whose step would
    /// intersect or come too close to the front takes shorter steps first (on by default).
    pub squeeze: bool,
    /// Multi-normals at sharp convex ridges and corners ([`crate::fans`], algorithms.md §3);
    /// off by default (see the module docs, *Default: off*).
    pub fans: bool,
    /// Fluid angle φ_fan (deg) above which a convex wall edge is a ridge edge for the fans.
    pub fan_ridge_angle_deg: f64,
    /// Largest angle Δθ (deg) between neighbouring fan columns: a ridge whose group directions
    /// are θ apart gets `K = max(2, ⌈θ / Δθ⌉)` sideways prisms.
    pub fan_step_deg: f64,
}

impl Default for LayerTuning {
    fn default() -> Self {
        Self {
            flat_angle_deg: 5.0,
            class_tolerance_deg: 5.0,
            group_angle_deg: 25.0,
            early_exit_deg: 30.0,
            visibility_margin_deg: 2.0,
            alpha_min: 0.3,
            alpha_max: 2.0,
            direction_smoothing_iters: 100,
            direction_smoothing_weight: 0.5,
            direction_smoothing_exponent: 2.0,
            warm_start_deg: 0.0,
            smoothing_max_angle_deg: 70.0,
            distance_smoothing_iters: 3,
            transition_stops: false,
            quality_stop: 0.1,
            proximity_factor: 0.3,
            gap_min_factor: 0.0,
            max_rebuild_passes: 64,
            near_concave_smoothing_step: 2.0,
            global_smoothing_step: 1.0,
            direction_smoothing_period: 3,
            direction_smoothing_repair_iters: 2,
            squeeze: true,
            fans: false,
            fan_ridge_angle_deg: 240.0,
            fan_step_deg: 30.0,
        }
    }
}

/// Parameters with every default filled in, as used (goes into the report).
#[derive(Clone, Debug, PartialEq)]
pub struct ResolvedParams {
    /// First-layer height `h0` used.
    pub first_height: f64,
    /// True when `first_height` was derived from the surface.
    pub first_height_derived: bool,
    /// Growth ratio μ.
    pub growth: f64,
    /// Maximum layer count n_l.
    pub num_layers: u32,
    /// Gap fraction ε1.
    pub gap_fraction: f64,
    /// Isotropic transition ratio.
    pub transition_ratio: f64,
    /// The body size the defaults were derived from (largest wall bounding-box extent).
    pub body_size: f64,
    /// Tuning knobs.
    pub tuning: LayerTuning,
    /// The progress callback of [`LayerParams::progress`].
    pub progress: Progress,
}

fn bad(name: &'static str, value: f64, reason: &'static str) -> LayerError {
    LayerError::InvalidParameter { name, value, reason }
}

impl LayerParams {
    /// Checks every parameter; absurd values (h0 ≤ 0, μ < 1, n_l = 0, NaN, ...) give
    /// [`LayerError::InvalidParameter`].
    pub fn validate(&self) -> Result<(), LayerError> {
        if let Some(h) = self.first_height {
            if !(h.is_finite() && h > 0.0) {
                return Err(bad("first_height", h, "must be finite and > 0"));
            }
        }
        if let Some(&h) = self.vertex_first_height.iter().find(|h| !(h.is_finite() && **h > 0.0)) {
            return Err(bad("vertex_first_height", h, "must be finite and > 0"));
        }
        if let Some(&mu) = self.vertex_growth.iter().find(|mu| !(mu.is_finite() && (1.0..=10.0).contains(*mu))) {
            return Err(bad("vertex_growth", mu, "must be finite, >= 1 and <= 10"));
        }
        if !(self.growth.is_finite() && self.growth >= 1.0) {
            return Err(bad("growth", self.growth, "must be finite and >= 1"));
        }
        if self.growth > 10.0 {
            return Err(bad("growth", self.growth, "must be <= 10"));
        }
        if self.num_layers == 0 {
            return Err(bad("num_layers", 0.0, "must be >= 1"));
        }
        if self.num_layers > 10_000 {
            return Err(bad("num_layers", self.num_layers as f64, "must be <= 10000"));
        }
        if !(self.gap_fraction >= 0.0 && self.gap_fraction <= 0.5) {
            return Err(bad("gap_fraction", self.gap_fraction, "must lie in [0, 0.5]"));
        }
        if self.transition_ratio.is_nan() || self.transition_ratio <= 0.0 {
            return Err(bad("transition_ratio", self.transition_ratio, "must be > 0 (inf disables)"));
        }
        let t = &self.tuning;
        let checks: [(&'static str, f64, f64, f64); 16] = [
            ("fan_ridge_angle_deg", t.fan_ridge_angle_deg, 180.0, 360.0),
            ("fan_step_deg", t.fan_step_deg, 1.0, 90.0),
            ("smoothing_max_angle_deg", t.smoothing_max_angle_deg, 0.0, 90.0),
            ("warm_start_deg", t.warm_start_deg, 0.0, 90.0),
            ("flat_angle_deg", t.flat_angle_deg, 0.0, 90.0),
            ("class_tolerance_deg", t.class_tolerance_deg, 0.0, 90.0),
            ("group_angle_deg", t.group_angle_deg, 0.0, 90.0),
            ("early_exit_deg", t.early_exit_deg, 0.0, 90.0),
            ("visibility_margin_deg", t.visibility_margin_deg, 0.0, 45.0),
            ("alpha_min", t.alpha_min, 1e-6, 1.0),
            ("alpha_max", t.alpha_max, 1.0, 10.0),
            ("direction_smoothing_weight", t.direction_smoothing_weight, 0.0, 1.0),
            ("direction_smoothing_exponent", t.direction_smoothing_exponent, 0.0, 8.0),
            ("quality_stop", t.quality_stop, 0.0, 1.0),
            ("proximity_factor", t.proximity_factor, 0.0, 10.0),
            ("gap_min_factor", t.gap_min_factor, 0.0, 1.0),
        ];
        for (name, v, lo, hi) in checks {
            if !(v >= lo && v <= hi) {
                return Err(bad(name, v, "out of range"));
            }
        }
        Ok(())
    }

    /// Validates and fills in the defaults from the surface: `h0 = min(1e-3 × body size,
    /// min(transition_ratio, 1) × S25 / μ^(n_l − 1))`, the body size being the largest extent
    /// of the bounding box of the wall points (`walls[patch]`) and `S25` the first quartile of
    /// the wall edge lengths, so that the last layer stays below the isotropic transition on
    /// most of the wall.
    pub fn resolve(&self, surface: &SurfaceMesh, walls: &[bool]) -> Result<ResolvedParams, LayerError> {
        self.validate()?;
        let mut lo = [f64::INFINITY; 3];
        let mut hi = [f64::NEG_INFINITY; 3];
        for (t, p) in surface.tris.iter().zip(&surface.tri_patch) {
            if !walls.get(p.idx()).copied().unwrap_or(false) {
                continue;
            }
            for v in t {
                if let Some(q) = surface.points.get(v.idx()) {
                    for k in 0..3 {
                        lo[k] = lo[k].min(q[k]);
                        hi[k] = hi[k].max(q[k]);
                    }
                }
            }
        }
        let size = (0..3).map(|k| hi[k] - lo[k]).fold(0.0_f64, f64::max);
        if !(size.is_finite() && size > 0.0) {
            return Err(LayerError::NoWall);
        }
        let derived = || {
            // 1e-3 × body size, but small enough that the last of n_l layers stays below the
            // isotropic transition on three quarters of the wall edges.
            let mut lens: Vec<f64> = Vec::new();
            for (t, p) in surface.tris.iter().zip(&surface.tri_patch) {
                if walls.get(p.idx()).copied().unwrap_or(false) {
                    for k in 0..3 {
                        if let (Some(a), Some(b)) =
                            (surface.points.get(t[k].idx()), surface.points.get(t[(k + 1) % 3].idx()))
                        {
                            let l = strata_mesh::geom::dist(*a, *b);
                            if l.is_finite() && l > 0.0 {
                                lens.push(l);
                            }
                        }
                    }
                }
            }
            let by_size = 1e-3 * size;
            if lens.is_empty() {
                return by_size;
            }
            let k = lens.len() / 4;
            let (_, s25, _) = lens.select_nth_unstable_by(k, f64::total_cmp);
            let last = self.growth.powi(self.num_layers as i32 - 1);
            let by_spacing = self.transition_ratio.min(1.0) * *s25 / last;
            if by_spacing.is_finite() && by_spacing > 0.0 {
                by_size.min(by_spacing)
            } else {
                by_size
            }
        };
        Ok(ResolvedParams {
            first_height: self.first_height.unwrap_or_else(derived),
            first_height_derived: self.first_height.is_none(),
            growth: self.growth,
            num_layers: self.num_layers,
            gap_fraction: self.gap_fraction,
            transition_ratio: self.transition_ratio,
            body_size: size,
            tuning: self.tuning.clone(),
            progress: self.progress.clone(),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn absurd_parameters_are_refused() {
        let ok = LayerParams::default();
        assert!(ok.validate().is_ok());
        for p in [
            LayerParams { first_height: Some(0.0), ..ok.clone() },
            LayerParams { first_height: Some(-1.0), ..ok.clone() },
            LayerParams { first_height: Some(f64::NAN), ..ok.clone() },
            LayerParams { growth: 0.9, ..ok.clone() },
            LayerParams { growth: f64::NAN, ..ok.clone() },
            LayerParams { num_layers: 0, ..ok.clone() },
            LayerParams { gap_fraction: 0.7, ..ok.clone() },
            LayerParams { gap_fraction: f64::NAN, ..ok.clone() },
            LayerParams { transition_ratio: 0.0, ..ok.clone() },
        ] {
            assert!(matches!(p.validate(), Err(LayerError::InvalidParameter { .. })), "{p:?}");
        }
    }
}
