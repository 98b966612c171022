//! The first-layer fan cells checked at planning time (module docs of [`super`], *Fallback*):
//! every node of the split front gets its planned direction (the most-normal normal of its
//! faces, visible with the margin; a fan's placed columns from its group columns as in the
//! first layer) and its first height, and the strip cells, the corner tets and the wall cells
//! at fan columns are checked at those images by exact `orient3d`, as the first layer checks
//! them. A fanned vertex whose cells fail is planned with one column instead.

use strata_mesh::geom::{add, scale};

use super::cells::{prism_cells, prism_keys, FanCell, Key};
use super::plan::Split;
use super::{group_columns, placed_dirs, tri_normal};
use crate::directions::{min_dot, strategy_three};
use crate::front::Front;
use crate::quality::{pyramid_valid, tet_valid};
use crate::transition::check_face;

/// The fanned vertices (surface vertex ids, sorted) whose planned first-layer cells are not
/// all valid: the fanned ends of a strip with an invalid cell, a corner with an invalid tet,
/// the fanned corners of a wall face whose element is invalid or has a negative ρ, and the
/// fans closed by the second strip-end column of a wall face (the first layer stops one of
/// two such columns on a face, [`super::FanRun::check_cells`]). `front` is the split front.
pub(super) fn planned_failures(front: &Front, split: &Split, sin_margin: f64) -> Vec<u32> {
    let nn = front.num_nodes();
    let pos = &front.node_pos;
    let mut dir = vec![[0.0; 3]; nn];
    let mut moving = vec![false; nn];
    let mut normals = Vec::new();
    for i in 0..nn {
        let row = front.node_faces.row(i);
        if row.is_empty() {
            continue;
        }
        normals.clear();
        normals.extend(row.iter().map(|&f| {
            let u = front.faces[f as usize];
            tri_normal(pos[u[0].idx()], pos[u[1].idx()], pos[u[2].idx()])
        }));
        if let Some(d) = strategy_three(&normals) {
            if min_dot(d, &normals) >= sin_margin {
                dir[i] = d;
                moving[i] = front.is_active(i);
            }
        }
    }
    let mut h = front.node_h0.clone();
    let mut placed = Vec::new();
    let (fan_nodes, corner_of, corners) = (&split.fan_nodes, &split.corner_of, &split.corners);
    let mut node_fan = vec![u32::MAX; nn];
    for fv in 0..fan_nodes.num_rows() {
        let row = fan_nodes.row(fv);
        for &n in row {
            node_fan[n as usize] = fv as u32;
        }
        let groups = group_columns(fan_nodes, corner_of, corners, fv);
        if groups.iter().all(|&g| moving[g as usize]) {
            placed.clear();
            placed_dirs(fan_nodes, corner_of, corners, fv, &|g| dir[g as usize], &mut placed);
            for &(n, d) in &placed {
                dir[n as usize] = d;
                moving[n as usize] = true;
            }
            let hm = groups.iter().map(|&g| front.node_h0[g as usize]).fold(f64::INFINITY, f64::min);
            for &n in row {
                h[n as usize] = hm;
            }
        } else {
            for &n in row {
                moving[n as usize] = false;
            }
        }
    }
    let img: Vec<[f64; 3]> =
        (0..nn).map(|n| if moving[n] { add(pos[n], scale(dir[n], h[n])) } else { pos[n] }).collect();
    let f0 = &split.front0;
    let key_pos = |k: Key| match k {
        Key::Base(v) => f0.node_pos[f0.vertex_node[v as usize].idx()],
        Key::Node(n) => img[n as usize],
    };
    let vertex_of = |fv: u32| front.node_base[fan_nodes.row(fv as usize)[0] as usize].0;
    let mut bad = Vec::new();
    let mut cells = Vec::new();
    // per single strip-end column: the fans it closes
    let mut closes: Vec<Vec<u32>> = vec![Vec::new(); nn];
    for s in &split.strips {
        let fans: Vec<u32> = s
            .ends
            .iter()
            .filter_map(|e| match *e {
                super::cells::End::Fan { fv, .. } => Some(fv),
                super::cells::End::Single { .. } => None,
            })
            .collect();
        for e in s.ends {
            if let super::cells::End::Single { node } = e {
                closes[node as usize].extend(&fans);
            }
        }
        let mut ok = true;
        for t in 0..s.k {
            cells.clear();
            let p = prism_keys(&split.rows, s, t, &moving, &|n| front.node_base[n as usize].0);
            prism_cells(s, t, &p, &mut cells);
            ok &= cells.iter().all(|c| match *c {
                FanCell::Tet(q) => tet_valid(&q.map(key_pos)),
                FanCell::Pyramid(q) => pyramid_valid(&q.map(key_pos)),
                FanCell::Invalid => false,
                FanCell::Dropped => true,
            });
        }
        if !ok {
            bad.extend(fans.iter().map(|&fv| vertex_of(fv)));
        }
    }
    for c in corners {
        if !c.tets(&moving).iter().all(|q| tet_valid(&q.map(key_pos))) {
            bad.push(c.base);
        }
    }
    for fc in &front.faces {
        let ends: Vec<usize> = fc.iter().map(|n| n.idx()).filter(|&n| !closes[n].is_empty() && moving[n]).collect();
        if ends.len() >= 2 {
            let last = ends.iter().copied().max().unwrap_or(0);
            bad.extend(closes[last].iter().map(|&fv| vertex_of(fv)));
        }
        if fc.iter().all(|n| node_fan[n.idx()] == u32::MAX) {
            continue;
        }
        let mv = fc.map(|n| moving[n.idx()]);
        let bot = fc.map(|n| pos[n.idx()]);
        let top = fc.map(|n| img[n.idx()]);
        if let Some(c) = check_face(bot, top, mv) {
            if !c.valid || c.worst_rho < 0.0 {
                bad.extend(fc.iter().filter(|n| node_fan[n.idx()] != u32::MAX).map(|n| vertex_of(node_fan[n.idx()])));
            }
        }
    }
    bad.sort_unstable();
    bad.dedup();
    bad
}
