//! Shared by the integration tests: an exact set-cover solver that shares
//! no code with `ballcover::cover` (its own reductions, components and
//! exhaustive search), to check the solver's bounds against.
#![allow(dead_code)]

use ballcover::cover::Instance;

/// A component left by [`reduce_and_split`]: instance ball and point
/// indices, and each ball's points as indices into `points`.
pub struct Component {
    /// Instance indices of the balls.
    pub balls: Vec<u32>,
    /// Instance indices of the points.
    pub points: Vec<u32>,
    /// Per ball, its points (indices into `points`), increasing.
    pub lists: Vec<Vec<u32>>,
}

impl Component {
    /// The component as an instance of its own.
    pub fn instance(&self) -> Instance {
        Instance::from_ball_lists(self.points.len(), &self.lists).unwrap()
    }
}

/// What the reductions leave: `forced` balls every optimum may contain, and
/// independent components. `OPT = forced + sum of the components' optima`.
pub struct Split {
    pub forced: usize,
    pub components: Vec<Component>,
}

fn is_subset(a: &[u32], b: &[u32]) -> bool {
    let mut j = 0;
    for &x in a {
        while j < b.len() && b[j] < x {
            j += 1;
        }
        if j == b.len() || b[j] != x {
            return false;
        }
        j += 1;
    }
    true
}

/// The three textbook reductions, applied naively until none fires (a
/// point in one ball forces it; a ball inside another goes; a point whose
/// balls include another point's balls goes; ties keep the lower index),
/// then connected components by union-find.
pub fn reduce_and_split(inst: &Instance) -> Split {
    let (nb, np) = (inst.num_balls(), inst.num_points());
    let mut bp: Vec<Vec<u32>> = (0..nb).map(|b| inst.ball_points(b).to_vec()).collect();
    let mut pb: Vec<Vec<u32>> = (0..np).map(|p| inst.point_balls(p).to_vec()).collect();
    let mut ball_live = vec![true; nb];
    let mut point_live = vec![true; np];
    let mut forced = 0;
    fn kill_ball(b: usize, bp: &mut [Vec<u32>], pb: &mut [Vec<u32>], live: &mut [bool]) {
        live[b] = false;
        for p in std::mem::take(&mut bp[b]) {
            pb[p as usize].retain(|&x| x as usize != b);
        }
    }
    fn kill_point(p: usize, bp: &mut [Vec<u32>], pb: &mut [Vec<u32>], live: &mut [bool]) {
        live[p] = false;
        for b in std::mem::take(&mut pb[p]) {
            bp[b as usize].retain(|&x| x as usize != p);
        }
    }
    loop {
        let mut changed = false;
        for p in 0..np {
            if point_live[p] && pb[p].len() == 1 {
                let b = pb[p][0] as usize;
                forced += 1;
                for q in bp[b].clone() {
                    kill_point(q as usize, &mut bp, &mut pb, &mut point_live);
                }
                kill_ball(b, &mut bp, &mut pb, &mut ball_live);
                changed = true;
            }
        }
        for a in 0..nb {
            if !ball_live[a] {
                continue;
            }
            let dominated = match bp[a].first() {
                None => true,
                Some(&p) => pb[p as usize].iter().any(|&b| {
                    let b = b as usize;
                    b != a && is_subset(&bp[a], &bp[b]) && (bp[a].len() < bp[b].len() || a > b)
                }),
            };
            if dominated {
                kill_ball(a, &mut bp, &mut pb, &mut ball_live);
                changed = true;
            }
        }
        for p in 0..np {
            if !point_live[p] {
                continue;
            }
            let b0 = pb[p][0] as usize;
            let dominates = bp[b0].iter().any(|&q| {
                let q = q as usize;
                q != p && is_subset(&pb[q], &pb[p]) && (pb[q].len() < pb[p].len() || p > q)
            });
            if dominates {
                kill_point(p, &mut bp, &mut pb, &mut point_live);
                changed = true;
            }
        }
        if !changed {
            break;
        }
    }
    // Components of the live balls, joined by shared live points.
    let mut parent: Vec<usize> = (0..nb).collect();
    fn root(parent: &mut [usize], mut x: usize) -> usize {
        while parent[x] != x {
            parent[x] = parent[parent[x]];
            x = parent[x];
        }
        x
    }
    for balls in pb.iter().filter(|l| !l.is_empty()) {
        let r0 = root(&mut parent, balls[0] as usize);
        for &b in &balls[1..] {
            let r = root(&mut parent, b as usize);
            parent[r] = r0;
        }
    }
    let mut by_root: std::collections::BTreeMap<usize, Vec<u32>> = Default::default();
    for b in (0..nb).filter(|&b| ball_live[b]) {
        by_root
            .entry(root(&mut parent, b))
            .or_default()
            .push(b as u32);
    }
    let components = by_root
        .into_values()
        .map(|balls| {
            let mut points: Vec<u32> = balls
                .iter()
                .flat_map(|&b| bp[b as usize].iter().copied())
                .collect();
            points.sort_unstable();
            points.dedup();
            let lists = balls
                .iter()
                .map(|&b| {
                    bp[b as usize]
                        .iter()
                        .map(|p| points.binary_search(p).unwrap() as u32)
                        .collect()
                })
                .collect();
            Component {
                balls,
                points,
                lists,
            }
        })
        .collect();
    Split { forced, components }
}

/// The minimum number of balls covering all `num_points` points, by trying
/// every subset of 1, 2, ... balls (at most `max_balls` balls, else `None`).
pub fn exhaustive(num_points: usize, lists: &[Vec<u32>], max_balls: usize) -> Option<usize> {
    let m = lists.len();
    if m > max_balls {
        return None;
    }
    let words = num_points.div_ceil(64).max(1);
    let masks: Vec<Vec<u64>> = lists
        .iter()
        .map(|l| {
            let mut w = vec![0u64; words];
            for &p in l {
                w[p as usize / 64] |= 1 << (p % 64);
            }
            w
        })
        .collect();
    let mut full = vec![u64::MAX; words];
    if num_points % 64 != 0 {
        full[words - 1] = (1u64 << (num_points % 64)) - 1;
    }
    if num_points == 0 {
        return Some(0);
    }
    // Is there a cover with `k` more balls, all of index >= `from`?
    fn any_cover(masks: &[Vec<u64>], full: &[u64], have: &[u64], from: usize, k: usize) -> bool {
        if have == full {
            return true;
        }
        if k == 0 {
            return false;
        }
        (from..masks.len()).any(|b| {
            let next: Vec<u64> = have.iter().zip(&masks[b]).map(|(x, y)| x | y).collect();
            any_cover(masks, full, &next, b + 1, k - 1)
        })
    }
    (0..=m).find(|&k| any_cover(&masks, &full, &vec![0u64; words], 0, k))
}

/// The optimum of `inst`, independently of the library: [`reduce_and_split`]
/// and [`exhaustive`] on every component, when each has at most
/// `max_balls` balls (else `None`).
pub fn optimum(inst: &Instance, max_balls: usize) -> Option<usize> {
    let split = reduce_and_split(inst);
    let mut opt = split.forced;
    for c in &split.components {
        opt += exhaustive(c.points.len(), &c.lists, max_balls)?;
    }
    Some(opt)
}
