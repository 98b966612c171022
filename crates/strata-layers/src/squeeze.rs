//! Squeezing before a collision stop: the layer heights shrink where fronts meet.
//!
//! A moving node that the global checks of a layer would stop for an intersection or for
//! proximity (criterion 3, [`crate::intersect`]) first takes a shorter step: its step, and the
//! heights of all its remaining layers, are multiplied by [`SQUEEZE_FACTOR`], and the layer's
//! rebuild pass checks its cells and the front again (exact `orient3d` and the same
//! intersection tests as any step). A node is squeezed at most [`MAX_SQUEEZES_PER_LAYER`]
//! times per layer, and never below [`MIN_SQUEEZE`] of its planned heights; after that it
//! stops as before. The rule only shortens steps along the node's own direction, so every
//! cell it builds passes the checks a full step would have to pass, and criterion 4 is
//! untouched: a squeezed node keeps its layer count, with a thinner stack.
//!
//! Where it matters: fronts that meet over a narrow concave feature of the wall, where the
//! gap rule's rays along the marching directions see no opposite wall (the concave edge of a
//! facet a few millimetres wide on an airliner's nose, the concave junction of a wing and a
//! fuselage once the stack is as thick as the wall's triangles). Without it the first
//! collision stops its node and criterion 4 stops every node within `n_l` rings of it.
//!
//! Nodes on slip planes (whose images are snapped into their plane) are not squeezed.

use strata_mesh::geom::{add, scale};

use crate::front::{Front, StopReason};
use crate::repair::{image_changed, LayerCounts};
use crate::transition::Lateral;

/// Factor on a squeezed node's step and remaining heights, per squeeze.
pub const SQUEEZE_FACTOR: f64 = 0.5;

/// Squeezes of one node within one layer before it stops.
pub const MAX_SQUEEZES_PER_LAYER: u8 = 3;

/// Smallest product of a node's squeeze factors (its heights never go below this fraction of
/// the planned ones).
pub const MIN_SQUEEZE: f64 = 1.0 / 64.0;

/// Per node, the squeezes made in the current layer.
#[derive(Clone, Debug, Default)]
pub(crate) struct SqueezeMarks(LayerCounts);

impl SqueezeMarks {
    pub(crate) fn new(nn: usize) -> Self {
        Self(LayerCounts::new(nn))
    }

    pub(crate) fn resize(&mut self, nn: usize) {
        self.0.resize(nn);
    }

    /// Clears the marks of the previous layer.
    pub(crate) fn new_layer(&mut self) {
        self.0.new_layer();
    }

    /// Replaces the intersection and proximity stops of moving nodes that may still be
    /// squeezed by a squeeze (see the module docs): their step and remaining heights shrink by
    /// [`SQUEEZE_FACTOR`], their image and lateral edge follow, and their faces are marked
    /// dirty for the next rebuild pass. The other stops stay in `stops`.
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn squeeze_before_stops(
        &mut self,
        front: &mut Front,
        img: &mut [[f64; 3]],
        lat: &mut [Lateral],
        moving: &[bool],
        dirty_face: &mut [bool],
        stops: &mut Vec<(usize, StopReason)>,
        in_plane: &[bool],
    ) {
        let nn = front.num_nodes();
        let mut last = usize::MAX;
        stops.retain(|&(i, r)| {
            if i == last {
                // a second stop of a node squeezed in this pass
                return false;
            }
            let collision = matches!(r, StopReason::Intersection | StopReason::Proximity);
            let next = front.squeeze(i) * SQUEEZE_FACTOR;
            if !collision || !moving[i] || in_plane[i] || self.0.get(i) >= MAX_SQUEEZES_PER_LAYER || next < MIN_SQUEEZE
            {
                return true;
            }
            if front.node_squeeze.is_empty() {
                front.node_squeeze = vec![1.0; nn];
            }
            front.node_squeeze[i] = next;
            self.0.bump(i);
            front.node_step[i] *= SQUEEZE_FACTOR;
            img[i] = add(front.node_pos[i], scale(front.node_dir[i], front.node_step[i]));
            image_changed(front, img, lat, dirty_face, i);
            last = i;
            false
        });
    }
}
