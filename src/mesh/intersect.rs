//! Self-intersections: pairs of triangles that meet other than along their
//! shared edge or corner, decided by exact orientation tests.
//!
//! A closed surface that passes through itself has no well-defined inside
//! near the crossing, so the labelling stage treats Voronoi vertices near
//! such triangles with extra care, and `check` reports them (as a warning:
//! the paper's preconditions assume a proper boundary, but many real meshes,
//! such as the shared dragon, have a few). Candidate pairs are those whose
//! bounding boxes overlap, found with a box hierarchy.

use super::TriMesh;
use crate::geom::predicates::{orient2d_projected, Sign, StaticFilter};
use crate::geom::{self, Aabb, Point3};
use rayon::prelude::*;

#[inline]
fn sgn(x: f64) -> i8 {
    (x > 0.0) as i8 - (x < 0.0) as i8
}

/// The exact orientation sign (-1, 0, +1) of four mesh points, through a
/// static filter over the mesh's bounding box. Only sign agreements are
/// used below, so the convention (here that of `predicates::orientation`)
/// does not matter.
#[derive(Clone, Copy)]
struct Orient(StaticFilter);

impl Orient {
    #[inline]
    fn sign(&self, a: Point3, b: Point3, c: Point3, d: Point3) -> i8 {
        match self.0.orientation(a, b, c, d) {
            Sign::Positive => 1,
            Sign::Zero => 0,
            Sign::Negative => -1,
        }
    }
}

/// Does the closed segment `[a, b]` meet the closed triangle `(c, d, e)`?
/// Exact; a segment in the triangle's plane is tested in 2D.
fn segment_meets_triangle(
    o: Orient,
    a: Point3,
    b: Point3,
    c: Point3,
    d: Point3,
    e: Point3,
) -> bool {
    let sa = o.sign(c, d, e, a);
    let sb = o.sign(c, d, e, b);
    if sa != 0 && sa == sb {
        return false;
    }
    if sa == 0 && sb == 0 {
        return coplanar_segment_meets_triangle(a, b, c, d, e);
    }
    let o1 = o.sign(a, b, c, d);
    let o2 = o.sign(a, b, d, e);
    let o3 = o.sign(a, b, e, c);
    (o1 >= 0 && o2 >= 0 && o3 >= 0) || (o1 <= 0 && o2 <= 0 && o3 <= 0)
}

/// The projection plane that keeps a triangle non-degenerate.
fn projection_axis(c: Point3, d: Point3, e: Point3) -> usize {
    projection_axis_of(geom::cross(geom::sub(d, c), geom::sub(e, c)))
}

fn coplanar_segment_meets_triangle(a: Point3, b: Point3, c: Point3, d: Point3, e: Point3) -> bool {
    let drop = projection_axis(c, d, e);
    let o = |p, q, r| sgn(orient2d_projected(p, q, r, drop));
    let inside = |x: Point3| {
        let (s1, s2, s3) = (o(c, d, x), o(d, e, x), o(e, c, x));
        (s1 >= 0 && s2 >= 0 && s3 >= 0) || (s1 <= 0 && s2 <= 0 && s3 <= 0)
    };
    if inside(a) || inside(b) {
        return true;
    }
    let crosses = |p: Point3, q: Point3| {
        let (s1, s2) = (o(a, b, p), o(a, b, q));
        let (s3, s4) = (o(p, q, a), o(p, q, b));
        s1 * s2 <= 0 && s3 * s4 <= 0 && !(s1 == 0 && s2 == 0)
    };
    crosses(c, d) || crosses(d, e) || crosses(e, c)
}

/// Do triangles `s` and `t` meet other than in the corners they share?
fn triangles_meet(o: Orient, m: &TriMesh, flat: &[bool], s: usize, t: usize) -> bool {
    let (ts, tt) = (m.triangles[s], m.triangles[t]);
    let mut shared = [0u32; 3];
    let mut n_shared = 0;
    for v in ts {
        if tt.contains(&v) {
            shared[n_shared] = v;
            n_shared += 1;
        }
    }
    let p = |v: u32| m.positions[v as usize];
    match n_shared {
        0 => {
            let [a, b, c] = ts.map(p);
            let [d, e, f] = tt.map(p);
            // Each triangle's corners all strictly on one side of the
            // other's plane: apart.
            let side = |x, y, z, q: [Point3; 3]| q.map(|w| o.sign(x, y, z, w));
            let s1 = side(a, b, c, [d, e, f]);
            if s1[0] != 0 && s1[0] == s1[1] && s1[1] == s1[2] {
                return false;
            }
            let s2 = side(d, e, f, [a, b, c]);
            if s2[0] != 0 && s2[0] == s2[1] && s2[1] == s2[2] {
                return false;
            }
            // Two meeting triangles have an edge of one meeting the other.
            [(a, b), (b, c), (c, a)]
                .iter()
                .any(|&(x, y)| segment_meets_triangle(o, x, y, d, e, f))
                || [(d, e), (e, f), (f, d)]
                    .iter()
                    .any(|&(x, y)| segment_meets_triangle(o, x, y, a, b, c))
        }
        1 => {
            // (v, a, b) and (v, c, d) meet beyond v only through the edge
            // opposite v of one of them.
            let v = shared[0];
            if flat[v as usize] {
                return false;
            }
            let opp = |tri: [u32; 3]| {
                let k = tri.iter().position(|&x| x == v).expect("shared");
                (p(tri[(k + 1) % 3]), p(tri[(k + 2) % 3]))
            };
            let ((a, b), (c, d)) = (opp(ts), opp(tt));
            let pv = p(v);
            segment_meets_triangle(o, a, b, pv, c, d) || segment_meets_triangle(o, c, d, pv, a, b)
        }
        // Triangles on a common edge (or equal) meet beyond it only when
        // folded flat onto each other, which the duplicate and winding
        // checks see.
        _ => false,
    }
}

/// The triangles that meet another triangle other than along a shared edge
/// or corner, sorted.
///
/// ```
/// use ballcover::mesh::{self_intersecting_triangles, TriMesh};
/// let cube = ballcover::shapes::cuboid([0.0; 3], [1.0; 3]);
/// assert!(self_intersecting_triangles(&cube).is_empty());
/// // Two cubes that overlap: their faces cross.
/// let mut m = cube.clone();
/// let other = ballcover::shapes::cuboid([0.5; 3], [1.5; 3]);
/// m.positions.extend(other.positions);
/// m.triangles.extend(other.triangles.iter().map(|t| t.map(|i| i + 8)));
/// assert!(!self_intersecting_triangles(&m).is_empty());
/// ```
pub fn self_intersecting_triangles(m: &TriMesh) -> Vec<u32> {
    let n = m.triangles.len();
    if n < 2 || !m.positions.iter().all(|p| p.iter().all(|c| c.is_finite())) {
        return Vec::new();
    }
    let boxes = triangle_boxes(m);
    let tree = BoxTree::new(&boxes);
    let o = Orient(StaticFilter::new(&m.positions));
    let flat = flat_stars(o, m);
    let meet = |s: u32, t: u32| triangles_meet(o, m, &flat, s as usize, t as usize);
    let mut hits = tree.self_join(0, 0, &meet);
    hits.sort_unstable();
    hits.dedup();
    hits
}

/// For each vertex, whether its triangles provably meet each other only in
/// shared edges and at the vertex: its link is one directed cycle, and
/// the triangles, projected along a coordinate axis, are all strictly
/// oriented the same way and wind around the vertex exactly once. Their
/// projections then fill disjoint angular sectors, so two of them that
/// share only the vertex cannot meet anywhere else (a common point would
/// project into both sectors). On a smooth surface this holds at almost
/// every vertex, and saves the exact tests of most pairs of triangles with
/// overlapping boxes, which are pairs around a vertex. The axis is the
/// dominant one of an f64 vertex normal: it only decides whether the
/// shortcut applies, never an answer.
fn flat_stars(o: Orient, m: &TriMesh) -> Vec<bool> {
    let nv = m.positions.len();
    let mut start = vec![0u32; nv + 1];
    for t in &m.triangles {
        for &v in t {
            if (v as usize) < nv {
                start[v as usize + 1] += 1;
            }
        }
    }
    for v in 0..nv {
        start[v + 1] += start[v];
    }
    // Each triangle at each of its corners as (a, b): the corners that
    // follow the vertex in the triangle's winding.
    let mut fill = start.clone();
    let mut links = vec![(0u32, 0u32); start[nv] as usize];
    for t in &m.triangles {
        if t.iter().any(|&v| v as usize >= nv) {
            return vec![false; nv];
        }
        for k in 0..3 {
            let v = t[k] as usize;
            links[fill[v] as usize] = (t[(k + 1) % 3], t[(k + 2) % 3]);
            fill[v] += 1;
        }
    }
    (0..nv)
        .into_par_iter()
        .map(|v| {
            let fan = &links[start[v] as usize..start[v + 1] as usize];
            if fan.len() < 3 || !link_is_one_cycle(fan) {
                return false;
            }
            let n = fan_normal(m, v, fan);
            winds_once(m, v, fan, n) || winds_once_along_normal(o, m, v, fan, n)
        })
        .collect()
}

/// Does every link vertex occur exactly once as a start and once as an end
/// (a union of directed cycles; several cycles wind more than once)?
fn link_is_one_cycle(fan: &[(u32, u32)]) -> bool {
    let mut from: Vec<u32> = fan.iter().map(|e| e.0).collect();
    let mut to: Vec<u32> = fan.iter().map(|e| e.1).collect();
    from.sort_unstable();
    to.sort_unstable();
    from == to && from.windows(2).all(|w| w[0] != w[1])
}

/// Do the fan triangles `(v, a, b)`, projected, all turn strictly the same
/// way, winding once around `v`? `turn(a, b)` is the orientation sign of
/// the projection of `(v, a, b)`; `level(x)` the side of `x` against a
/// fixed half-plane from `v` (a half-line in the projection).
fn winds_once_by(
    fan: &[(u32, u32)],
    turn: impl Fn(u32, u32) -> i8,
    level: impl Fn(u32) -> i8,
) -> bool {
    let mut orientation = 0i8;
    let mut crossings = 0;
    for &(a, b) in fan {
        let o = turn(a, b);
        if o == 0 || (orientation != 0 && o != orientation) {
            return false;
        }
        orientation = o;
        // Turning counter-clockwise (after swapping a clockwise fan's
        // ends), from below the half-line to level or above, is one pass
        // of it.
        let (a, b) = if o > 0 { (a, b) } else { (b, a) };
        if level(a) < 0 && level(b) >= 0 {
            crossings += 1;
        }
    }
    crossings == 1
}

/// [`winds_once_by`], projecting along the coordinate axis the fan normal
/// `n` leans on most; the half-line runs from the vertex along the
/// projection plane's first axis.
fn winds_once(m: &TriMesh, v: usize, fan: &[(u32, u32)], n: Point3) -> bool {
    let p = |i: u32| m.positions[i as usize];
    let pv = m.positions[v];
    let drop = projection_axis_of(n);
    // The second coordinate of the projection plane, as in
    // `orient2d_projected`.
    let y = [2, 0, 1][drop];
    winds_once_by(
        fan,
        |a, b| sgn(orient2d_projected(pv, p(a), p(b), drop)),
        |x| i8::from(p(x)[y] > pv[y]) - i8::from(p(x)[y] < pv[y]),
    )
}

/// The sum of the fan triangles' normals (in f64: it only picks a
/// projection).
fn fan_normal(m: &TriMesh, v: usize, fan: &[(u32, u32)]) -> Point3 {
    let p = |i: u32| m.positions[i as usize];
    let pv = m.positions[v];
    let mut normal = [0.0f64; 3];
    for &(a, b) in fan {
        let c = geom::cross(geom::sub(p(a), pv), geom::sub(p(b), pv));
        for k in 0..3 {
            normal[k] += c[k];
        }
    }
    normal
}

/// As [`winds_once`], projecting along the fan normal `n` instead of a
/// coordinate axis (for fans no axis sees whole, such as those along the
/// edges of CAD parts whose faces are parallel to the axes). The
/// direction is that from the vertex to a point `q` a little along the
/// normal, and the reference half-plane passes through a point `r` beside
/// it: every test is an exact orientation of mesh points and `q`, `r`.
fn winds_once_along_normal(
    o: Orient,
    m: &TriMesh,
    v: usize,
    fan: &[(u32, u32)],
    n: Point3,
) -> bool {
    let p = |i: u32| m.positions[i as usize];
    let pv = m.positions[v];
    let len = geom::dot(n, n).sqrt();
    let reach = geom::dist2(pv, p(fan[0].0)).sqrt();
    if !(len > 0.0 && reach > 0.0 && (reach / len).is_finite()) {
        return false;
    }
    let q = [0, 1, 2].map(|k| pv[k] + n[k] * (reach / len));
    // A direction across the normal: its cross product with the axis the
    // normal leans on least.
    let k = (0..3)
        .min_by(|&i, &j| n[i].abs().total_cmp(&n[j].abs()))
        .unwrap_or(0);
    let mut axis = [0.0; 3];
    axis[k] = 1.0;
    let t = geom::cross(n, axis);
    let tl = geom::dot(t, t).sqrt();
    if tl.is_nan() || tl <= 0.0 {
        return false;
    }
    let r = [0, 1, 2].map(|i| pv[i] + t[i] * (reach / tl));
    // Orientation of the projection of (v, x, y) along q - v.
    let turn = |x: Point3, y: Point3| o.sign(pv, x, y, q);
    winds_once_by(fan, |a, b| turn(p(a), p(b)), |x| turn(r, p(x)))
}

/// The axis of the largest component of `n`.
fn projection_axis_of(n: Point3) -> usize {
    let (ax, ay, az) = (n[0].abs(), n[1].abs(), n[2].abs());
    if ax >= ay && ax >= az {
        0
    } else if ay >= az {
        1
    } else {
        2
    }
}

/// The bounding box of every triangle.
fn triangle_boxes(m: &TriMesh) -> Vec<Aabb> {
    m.triangles
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|i| m.positions[i as usize]);
            Aabb {
                lo: [0, 1, 2].map(|k| a[k].min(b[k]).min(c[k])),
                hi: [0, 1, 2].map(|k| a[k].max(b[k]).max(c[k])),
            }
        })
        .collect()
}

/// Triangles per leaf of the [`BoxTree`].
const BOX_LEAF: usize = 6;

/// Tree levels of [`BoxTree::self_join`] that fork parallel tasks (a few
/// times more tasks than cores, to balance the load).
const PARALLEL_DEPTH: u32 = 6;

/// Records `s` and `t` when they meet (tested with the smaller first, so
/// that the test sees each pair the same way whatever the tree's order).
fn test_pair(s: u32, t: u32, meet: &impl Fn(u32, u32) -> bool, out: &mut Vec<u32>) {
    let (s, t) = (s.min(t), s.max(t));
    if meet(s, t) {
        out.push(s);
        out.push(t);
    }
}

/// A bounding-box hierarchy over the triangles' boxes, split at the median
/// of the box centres along the longest axis. Unlike a uniform grid, its
/// cost does not depend on how triangle sizes vary (CAD faces next to fine
/// fillets, filled holes).
struct BoxTree {
    /// `(box, start, end, right child)`: a leaf when `right == 0`; the left
    /// child is the next node.
    nodes: Vec<(Aabb, u32, u32, u32)>,
    /// Triangle numbers, leaf by leaf, with their boxes.
    items: Vec<(u32, Aabb)>,
}

impl BoxTree {
    fn new(boxes: &[Aabb]) -> BoxTree {
        // Twice the centres (the halving does not change the order).
        let centres: Vec<Point3> = boxes
            .iter()
            .map(|b| [0, 1, 2].map(|k| b.lo[k] + b.hi[k]))
            .collect();
        let mut order: Vec<u32> = (0..boxes.len() as u32).collect();
        let mut nodes = Vec::with_capacity(2 * boxes.len() / BOX_LEAF + 1);
        build_box_tree(&mut order, boxes, &centres, 0, &mut nodes);
        let items = order.iter().map(|&i| (i, boxes[i as usize])).collect();
        BoxTree { nodes, items }
    }

    fn is_leaf(&self, i: u32) -> bool {
        self.nodes[i as usize].3 == 0
    }

    fn children(&self, i: u32) -> (u32, u32) {
        (i + 1, self.nodes[i as usize].3)
    }

    fn leaf_items(&self, i: u32) -> &[(u32, Aabb)] {
        let (_, start, end, _) = self.nodes[i as usize];
        &self.items[start as usize..end as usize]
    }

    /// Both triangles of every pair under node `i` whose boxes overlap and
    /// for which `meet` holds (each pair tested once), in no particular
    /// order. The top levels run in parallel.
    fn self_join(&self, i: u32, depth: u32, meet: &(impl Fn(u32, u32) -> bool + Sync)) -> Vec<u32> {
        let mut out = Vec::new();
        if self.is_leaf(i) {
            let items = self.leaf_items(i);
            for (x, (s, sb)) in items.iter().enumerate() {
                for (t, tb) in &items[x + 1..] {
                    if sb.overlaps(tb) {
                        test_pair(*s, *t, meet, &mut out);
                    }
                }
            }
            return out;
        }
        let (l, r) = self.children(i);
        if depth < PARALLEL_DEPTH {
            let (mut x, (y, z)) = rayon::join(
                || self.self_join(l, depth + 1, meet),
                || {
                    rayon::join(
                        || self.self_join(r, depth + 1, meet),
                        || {
                            let mut z = Vec::new();
                            self.cross_join(l, r, meet, &mut z);
                            z
                        },
                    )
                },
            );
            x.extend(y);
            x.extend(z);
            return x;
        }
        out.extend(self.self_join(l, depth + 1, meet));
        out.extend(self.self_join(r, depth + 1, meet));
        self.cross_join(l, r, meet, &mut out);
        out
    }

    /// The pairs with one triangle under `a` and the other under `b`.
    fn cross_join(&self, a: u32, b: u32, meet: &impl Fn(u32, u32) -> bool, out: &mut Vec<u32>) {
        if !self.nodes[a as usize].0.overlaps(&self.nodes[b as usize].0) {
            return;
        }
        match (self.is_leaf(a), self.is_leaf(b)) {
            (true, true) => {
                for (s, sb) in self.leaf_items(a) {
                    for (t, tb) in self.leaf_items(b) {
                        if sb.overlaps(tb) {
                            test_pair(*s, *t, meet, out);
                        }
                    }
                }
            }
            // Descend the larger subtree (by item count) first.
            (false, leaf_b) if leaf_b || self.size(a) >= self.size(b) => {
                let (l, r) = self.children(a);
                self.cross_join(l, b, meet, out);
                self.cross_join(r, b, meet, out);
            }
            _ => {
                let (l, r) = self.children(b);
                self.cross_join(a, l, meet, out);
                self.cross_join(a, r, meet, out);
            }
        }
    }

    fn size(&self, i: u32) -> u32 {
        let (_, start, end, _) = self.nodes[i as usize];
        end - start
    }
}

fn build_box_tree(
    order: &mut [u32],
    boxes: &[Aabb],
    centres: &[Point3],
    offset: usize,
    nodes: &mut Vec<(Aabb, u32, u32, u32)>,
) {
    let bound = order.iter().fold(Aabb::EMPTY, |mut acc, &i| {
        acc.grow(&boxes[i as usize]);
        acc
    });
    let id = nodes.len();
    nodes.push((bound, offset as u32, (offset + order.len()) as u32, 0));
    if order.len() <= BOX_LEAF {
        return;
    }
    let mut clo = [f64::INFINITY; 3];
    let mut chi = [f64::NEG_INFINITY; 3];
    for &i in order.iter() {
        let c = centres[i as usize];
        for k in 0..3 {
            clo[k] = clo[k].min(c[k]);
            chi[k] = chi[k].max(c[k]);
        }
    }
    let axis = (0..3)
        .max_by(|&i, &j| (chi[i] - clo[i]).total_cmp(&(chi[j] - clo[j])))
        .unwrap_or(0);
    let mid = order.len() / 2;
    // Ties broken by triangle number: the tree, and so the order of the
    // tests, is deterministic.
    order.select_nth_unstable_by_key(mid, |&i| (geom::ordered_bits(centres[i as usize][axis]), i));
    let (left, right) = order.split_at_mut(mid);
    build_box_tree(left, boxes, centres, offset, nodes);
    let r = nodes.len() as u32;
    build_box_tree(right, boxes, centres, offset + mid, nodes);
    nodes[id].3 = r;
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geom::predicates::StaticFilter;

    /// Every pair of triangles, with no spatial search.
    fn brute_force(m: &TriMesh) -> Vec<u32> {
        let o = Orient(StaticFilter::new(&m.positions));
        let bx = triangle_boxes(m);
        // No vertex's fan is taken as proven flat.
        let exhaustive = vec![false; m.positions.len()];
        let mut hits = Vec::new();
        for s in 0..m.triangles.len() {
            for t in s + 1..m.triangles.len() {
                // Triangles with disjoint boxes cannot meet.
                if bx[s].overlaps(&bx[t]) && triangles_meet(o, m, &exhaustive, s, t) {
                    hits.push(s as u32);
                    hits.push(t as u32);
                }
            }
        }
        hits.sort_unstable();
        hits.dedup();
        hits
    }

    /// Splitmix-style generator for reproducible soups.
    fn next(state: &mut u64) -> f64 {
        *state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = *state;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }

    #[test]
    fn box_tree_search_finds_what_all_pairs_find() {
        // Random triangle soups of mixed sizes, some sharing vertices, on
        // a coarse lattice (so that coplanar and touching cases occur).
        for seed in 0..40u64 {
            let mut st = seed;
            let nv = 12 + (seed as usize % 20);
            let positions: Vec<Point3> = (0..nv)
                .map(|_| {
                    let scale = if next(&mut st) < 0.2 { 8.0 } else { 2.0 };
                    [0, 1, 2].map(|_| (next(&mut st) * scale).floor())
                })
                .collect();
            let triangles: Vec<[u32; 3]> = (0..30)
                .map(|_| [0, 1, 2].map(|_| (next(&mut st) * nv as f64) as u32))
                .filter(|t| t[0] != t[1] && t[1] != t[2] && t[0] != t[2])
                .collect();
            let m = TriMesh {
                positions,
                triangles,
                ..TriMesh::default()
            };
            assert_eq!(
                self_intersecting_triangles(&m),
                brute_force(&m),
                "seed {seed}"
            );
        }
    }

    #[test]
    fn box_tree_search_matches_all_pairs_on_a_shape_with_overlaps() {
        // Two knots of tube crossing each other, plus a large flat box.
        let mut m = crate::shapes::torus(1.0, 0.3, 24, 12);
        let other = crate::shapes::torus(1.0, 0.3, 20, 10);
        let k = m.positions.len() as u32;
        m.positions
            .extend(other.positions.iter().map(|p| [p[0] + 0.9, p[2], p[1]]));
        m.triangles
            .extend(other.triangles.iter().map(|t| t.map(|i| i + k)));
        let slab = crate::shapes::cuboid([-2.0, -2.0, -0.05], [3.0, 2.0, 0.05]);
        let k = m.positions.len() as u32;
        m.positions.extend(slab.positions);
        m.triangles
            .extend(slab.triangles.iter().map(|t| t.map(|i| i + k)));
        let found = self_intersecting_triangles(&m);
        assert!(!found.is_empty());
        assert_eq!(found, brute_force(&m));
    }

    #[test]
    fn box_tree_search_matches_all_pairs_on_a_self_intersecting_robot_link() {
        let path = crate::testdata::mesh_path("robots/panda_visual/link2.obj");
        let m = crate::mesh::load(&path, None, &crate::Settings::default()).expect("readable");
        let found = self_intersecting_triangles(&m);
        assert!(!found.is_empty());
        assert_eq!(found, brute_force(&m));
    }

    #[test]
    fn fans_winding_once_or_twice_match_all_pairs() {
        // A vertex with one cycle of neighbours at random heights, going
        // round once (never self-intersecting: the shortcut applies) or
        // twice (the triangles overlap in projection and some cross).
        let mut crossing_cases = 0;
        for seed in 0..200u64 {
            let mut st = seed;
            let k = 5 + (seed as usize % 6);
            let winds = 1 + (seed % 2) as usize;
            let mut positions = vec![[0.0, 0.0, 0.0]];
            for i in 0..k {
                let angle =
                    std::f64::consts::TAU * (winds * i) as f64 / k as f64 + 0.3 * next(&mut st);
                let r = 0.5 + next(&mut st);
                positions.push([r * angle.cos(), r * angle.sin(), next(&mut st) - 0.5]);
            }
            let triangles: Vec<[u32; 3]> = (0..k as u32)
                .map(|i| [0, 1 + i, 1 + (i + 1) % k as u32])
                .collect();
            let m = TriMesh {
                positions,
                triangles,
                ..TriMesh::default()
            };
            let found = self_intersecting_triangles(&m);
            if winds == 1 {
                assert!(found.is_empty(), "seed {seed}");
            }
            crossing_cases += usize::from(!found.is_empty());
            assert_eq!(found, brute_force(&m), "seed {seed}");
        }
        assert!(crossing_cases > 10, "{crossing_cases}");
    }

    #[test]
    fn box_corner_fans_are_proven_flat_along_their_normals() {
        // No coordinate axis sees a box corner's three faces whole; the
        // corner's normal does.
        let cube = crate::shapes::cuboid([0.0; 3], [1.0, 2.0, 3.0]);
        let o = Orient(StaticFilter::new(&cube.positions));
        assert!(flat_stars(o, &cube).iter().all(|&f| f));
        // A corner pulled out through the top face: its triangles cross
        // the top's, which the shortcut must not hide.
        let mut dent = cube.clone();
        dent.positions[0] = [0.5, 1.0, 3.5];
        let found = self_intersecting_triangles(&dent);
        assert!(!found.is_empty());
        assert_eq!(found, brute_force(&dent));
        // Voxel shapes: axis-aligned faces, edges and corners everywhere.
        let steps = crate::shapes::voxels([4, 3, 3], |i, j, k| (i + j * k) % 3 != 0);
        assert_eq!(self_intersecting_triangles(&steps), brute_force(&steps));
    }
}
