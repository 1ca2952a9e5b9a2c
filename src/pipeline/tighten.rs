//! After a surface cover: the balls made tighter, stage by stage, each of
//! which keeps every point of the surface in some ball
//! ([`crate::fit::fit`], [`crate::shrink::shrink`],
//! [`crate::fit::shrink_union`], [`crate::fit::descend`]).

use crate::fit::{self, Centres, DescentStats, FitStats, UnionStats};
use crate::geom::kdtree::BallIndex;
use crate::geom::{dist2, Ball};
use crate::mesh::ValidMesh;
use crate::settings::Settings;
use crate::shrink::{self, ShrinkStats};
use crate::solid::{Side, WindingNumber};

/// What each stage did (`None`: not run).
#[derive(Default)]
pub(super) struct Tightening {
    pub fit: Option<FitStats>,
    pub shrink: Option<ShrinkStats>,
    pub united: Option<UnionStats>,
    pub descent: Option<DescentStats>,
}

/// Tightens `balls`, the candidates `chosen` of `all` (whose depths, the
/// pole radii before the offset, are `depth`), on the sampled `mesh`, when
/// [`Settings::shrink`] asks for it: with [`Settings::fit`] each moves to
/// a better inner pole for its share of the triangles (those two balls
/// hold handed out by pieces), else each shrinks to its share of the
/// triangles at its pole; then each shrinks to the parts no other ball
/// holds (some are dropped); with [`Settings::fit`], a descent on the
/// union's outside volume moves them again.
pub(super) fn tighten(
    mesh: &ValidMesh,
    all: &[Ball],
    depth: &[f64],
    chosen: &[u32],
    balls: &mut Vec<Ball>,
    settings: &Settings,
) -> Tightening {
    let m = mesh.mesh();
    let margin = shrink::margin(&m.positions);
    let centres: Vec<_> = all.iter().map(|b| b.center).collect();
    let pool = || Centres {
        centres: &centres,
        depth,
    };
    let mut at = chosen.to_vec();
    let mut out = Tightening::default();
    if !settings.shrink {
        // The paper's radii, at the poles.
        return out;
    }
    if settings.fit {
        let parts = fit::split_shared(&m.positions, &m.triangles, balls, fit::FIT_LEVELS);
        out.fit = Some(fit::fit(&parts, pool(), balls, &mut at, margin));
    } else {
        // Without fitting, every triangle is still whole in a ball: each
        // goes to the holder with the most room.
        let current = balls.clone();
        let index = BallIndex::new(&current, 0.0);
        out.shrink = Some(shrink::shrink(&m.positions, &m.triangles, balls, |t| {
            let tri = m.triangles[t];
            let mut near = Vec::new();
            index.holding(m.positions[tri[0] as usize], &mut near);
            near.sort_unstable();
            near.retain(|&k| {
                let b = &current[k as usize];
                tri.iter()
                    .all(|&i| dist2(m.positions[i as usize], b.center) <= b.radius * b.radius)
            });
            near.into_iter().map(|k| k as usize)
        }));
    }
    out.united = Some(fit::shrink_union(
        &m.positions,
        &m.triangles,
        balls,
        &mut at,
        margin,
    ));
    if settings.fit {
        // Inside as the mesh decides it: on the triangles a sampled mesh
        // refines (fewer of them, and fewer boundary loops to cap).
        let sm = mesh.solid_mesh();
        let solid = WindingNumber::new(&sm.positions, &sm.triangles);
        out.descent = Some(fit::descend(
            &m.positions,
            &m.triangles,
            pool(),
            balls,
            &mut at,
            margin,
            |qs| {
                solid
                    .sides(qs, 0.0)
                    .into_iter()
                    .map(|s| s == Side::Inside)
                    .collect()
            },
        ));
    }
    out
}
