//! `--cover surface`: the set-cover instance whose elements are the
//! triangles, and the extra candidate balls it needs.

use super::PipelineError;
use crate::cover;
use crate::geom::{Ball, Point3};
use crate::mesh::ValidMesh;

/// The balls of `inst` that contain all three corners of triangle `t`:
/// the intersection of the corners' sorted ball lists, by one merge.
fn balls_containing(inst: &cover::Instance, t: &[u32; 3]) -> Vec<u32> {
    let [a, b, c] = t.map(|i| inst.point_balls(i as usize));
    let (mut j, mut k) = (0, 0);
    let mut out = Vec::new();
    for &x in a {
        while j < b.len() && b[j] < x {
            j += 1;
        }
        if j == b.len() {
            break;
        }
        if b[j] != x {
            continue;
        }
        while k < c.len() && c[k] < x {
            k += 1;
        }
        if k == c.len() {
            break;
        }
        if c[k] == x {
            out.push(x);
        }
    }
    out
}

/// The smallest ball around a triangle: centred at its circumcentre when
/// that lies inside (an acute triangle), else at the middle of its longest
/// edge; the radius is the smallest that contains every corner
/// ([`Ball::around`]).
fn smallest_enclosing_ball(a: Point3, b: Point3, c: Point3) -> Ball {
    use crate::geom::{cross, dist2, dot, sub};
    let (ab, ac) = (sub(b, a), sub(c, a));
    let n = cross(ab, ac);
    let nn = dot(n, n);
    let mut centre = None;
    if nn > 0.0 {
        // Circumcentre relative to a: (|ab|^2 (ac x n) + |ac|^2 (n x ab)) / (2 |n|^2).
        let (l1, l2) = (dot(ab, ab), dot(ac, ac));
        let (p, q) = (cross(ac, n), cross(n, ab));
        let off = [0, 1, 2].map(|k| (l1 * p[k] + l2 * q[k]) / (2.0 * nn));
        let cc = [a[0] + off[0], a[1] + off[1], a[2] + off[2]];
        // Inside iff every angle is acute.
        let acute =
            dot(ab, ac) > 0.0 && dot(sub(a, b), sub(c, b)) > 0.0 && dot(sub(a, c), sub(b, c)) > 0.0;
        if acute {
            centre = Some(cc);
        }
    }
    let centre = centre.unwrap_or_else(|| {
        let edges = [(a, b), (b, c), (c, a)];
        let (p, q) = edges
            .into_iter()
            .max_by(|x, y| dist2(x.0, x.1).total_cmp(&dist2(y.0, y.1)))
            .expect("three edges");
        [
            (p[0] + q[0]) / 2.0,
            (p[1] + q[1]) / 2.0,
            (p[2] + q[2]) / 2.0,
        ]
    });
    Ball::around(centre, [a, b, c].into_iter())
}

/// The set-cover instance whose elements are the triangles: a ball covers a
/// triangle when it contains its three corners. Triangles that no candidate
/// contains get their smallest enclosing ball as an extra candidate
/// (returned with the offset added).
pub(super) fn triangle_instance(
    mesh: &ValidMesh,
    mut unshifted: Vec<Ball>,
    mut generators: Vec<Vec<u32>>,
    eps: f64,
) -> Result<(cover::Instance, Vec<Ball>), PipelineError> {
    use rayon::prelude::*;
    let m = mesh.mesh();
    let by_vertex = cover::incidence(&m.positions, &unshifted, eps, &generators)?;
    let mut holders: Vec<Vec<u32>> = m
        .triangles
        .par_iter()
        .map(|t| balls_containing(&by_vertex, t))
        .collect();
    let mut added = Vec::new();
    for (t, tri) in m.triangles.iter().enumerate() {
        if holders[t].is_empty() {
            let [a, b, c] = tri.map(|i| m.positions[i as usize]);
            let ball = smallest_enclosing_ball(a, b, c);
            unshifted.push(ball);
            let mut g = tri.to_vec();
            g.sort_unstable();
            generators.push(g);
            added.push(Ball {
                center: ball.center,
                radius: ball.radius + eps,
            });
        }
    }
    if !added.is_empty() {
        let inst = cover::incidence(&m.positions, &unshifted, eps, &generators)?;
        holders = m
            .triangles
            .par_iter()
            .map(|t| balls_containing(&inst, t))
            .collect();
    }
    // Triangles per ball: each triangle listed by the balls containing all
    // three of its corners, in increasing order of triangle.
    let mut lists: Vec<Vec<u32>> = vec![Vec::new(); unshifted.len()];
    for (t, hs) in holders.iter().enumerate() {
        for &x in hs {
            lists[x as usize].push(t as u32);
        }
    }
    drop(holders);
    Ok((
        cover::Instance::from_ball_lists(m.triangles.len(), &lists)?,
        added,
    ))
}
