//! Node and face bookkeeping of the fans: columns appended and removed, the front's
//! adjacency rebuilt from its faces (coordinate-free).

use strata_mesh::{Csr, NodeId};

use crate::front::Front;

/// Appends a node that copies node `i`'s state (same base, position, layer); returns its id.
pub(super) fn append_node_like(front: &mut Front, i: usize) -> u32 {
    let id = front.num_nodes() as u32;
    front.node_base.push(front.node_base[i]);
    front.node_top.push(front.node_top[i]);
    front.node_pos.push(front.node_pos[i]);
    front.node_dir.push(front.node_dir[i]);
    front.node_step.push(front.node_step[i]);
    front.node_h0.push(front.node_h0[i]);
    if !front.node_growth.is_empty() {
        front.node_growth.push(front.node_growth[i]);
    }
    if !front.node_squeeze.is_empty() {
        front.node_squeeze.push(front.node_squeeze[i]);
    }
    front.node_layer.push(front.node_layer[i]);
    front.node_state.push(front.node_state[i]);
    front.node_class.push(front.node_class[i]);
    id
}

/// Keeps the nodes with `keep[i]` in order (their per-node arrays; faces are remapped by the
/// caller).
pub(super) fn retain_nodes(front: &mut Front, keep: &[bool]) {
    fn r<T: Copy>(v: &mut Vec<T>, keep: &[bool]) {
        let mut k = 0;
        v.retain(|_| {
            k += 1;
            keep[k - 1]
        });
    }
    r(&mut front.node_base, keep);
    r(&mut front.node_top, keep);
    r(&mut front.node_pos, keep);
    r(&mut front.node_dir, keep);
    r(&mut front.node_step, keep);
    r(&mut front.node_h0, keep);
    r(&mut front.node_growth, keep);
    r(&mut front.node_squeeze, keep);
    r(&mut front.node_layer, keep);
    r(&mut front.node_state, keep);
    r(&mut front.node_class, keep);
}

/// Recomputes the front's faces around each node, neighbours and face adjacency from
/// `front.faces` (an edge pairs the two faces that traverse it in opposite senses; an edge
/// used once, or otherwise, has no neighbour).
pub(crate) fn rebuild_topology(front: &mut Front) {
    let nn = front.num_nodes();
    let faces = &front.faces;
    front.node_faces =
        Csr::from_pairs(nn, faces.iter().enumerate().flat_map(|(f, t)| t.iter().map(move |n| (n.idx(), f as u32))));
    let mut nbrs: Csr<NodeId> = Csr::new();
    let mut row: Vec<NodeId> = Vec::with_capacity(32);
    for i in 0..nn {
        row.clear();
        for &f in front.node_faces.row(i) {
            row.extend(faces[f as usize].iter().copied().filter(|n| n.idx() != i));
        }
        row.sort_unstable();
        row.dedup();
        nbrs.push_row(&row);
    }
    front.node_nbrs = nbrs;
    let mut edges: Vec<(u32, u32, u32, u8)> = Vec::with_capacity(3 * faces.len());
    for (f, t) in faces.iter().enumerate() {
        for e in 0..3 {
            let (a, b) = (t[e].0, t[(e + 1) % 3].0);
            edges.push((a.min(b), a.max(b), f as u32, e as u8));
        }
    }
    edges.sort_unstable();
    let mut adj = vec![[u32::MAX; 3]; faces.len()];
    let mut i = 0;
    while i < edges.len() {
        let mut j = i + 1;
        while j < edges.len() && edges[j].0 == edges[i].0 && edges[j].1 == edges[i].1 {
            j += 1;
        }
        if j == i + 2 {
            let (g0, g1) = (edges[i], edges[i + 1]);
            let fwd = |g: (u32, u32, u32, u8)| faces[g.2 as usize][g.3 as usize].0 == g.0;
            if fwd(g0) != fwd(g1) {
                adj[g0.2 as usize][g0.3 as usize] = 3 * g1.2 + g1.3 as u32;
                adj[g1.2 as usize][g1.3 as usize] = 3 * g0.2 + g0.3 as u32;
            }
        }
        i = j;
    }
    front.face_adj = adj;
}
