//! Chaining curves into region loops: every curve names the two regions it
//! separates; the loops of a region are found by walking its curves from key
//! point to key point, then oriented counter-clockwise.

use super::RegionKind;
use super::error::GeometryError;
use super::{EyeGeometry, GeometryRegion, LoopPiece, RegionId};
use std::collections::HashMap;

pub(crate) fn chain_regions(
    g: &EyeGeometry,
    sclera_kind: RegionKind,
) -> Result<Vec<GeometryRegion>, GeometryError> {
    let mut out = Vec::new();
    for id in RegionId::ALL {
        let mine: Vec<usize> = (0..g.curves.len())
            .filter(|&c| g.curves[c].sides.contains(&Some(id)))
            .collect();
        if mine.is_empty() {
            continue;
        }
        let mut at: HashMap<usize, Vec<usize>> = HashMap::new();
        for &c in &mine {
            at.entry(g.curves[c].start).or_default().push(c);
            at.entry(g.curves[c].end).or_default().push(c);
        }
        let broken = || {
            GeometryError::new(
                "geometry",
                format!("the boundary of the {} region is not closed", id.name()),
            )
        };
        if at.values().any(|v| v.len() != 2) {
            return Err(broken());
        }
        let mut used: HashMap<usize, bool> = mine.iter().map(|&c| (c, false)).collect();
        let mut loops = Vec::new();
        for &c0 in &mine {
            if used[&c0] {
                continue;
            }
            used.insert(c0, true);
            let mut lp = vec![LoopPiece {
                curve: c0,
                reversed: false,
            }];
            let start = g.curves[c0].start;
            let mut cur = g.curves[c0].end;
            while cur != start {
                let next = *at[&cur].iter().find(|c| !used[c]).ok_or_else(broken)?;
                used.insert(next, true);
                let reversed = g.curves[next].end == cur;
                cur = if reversed {
                    g.curves[next].start
                } else {
                    g.curves[next].end
                };
                lp.push(LoopPiece {
                    curve: next,
                    reversed,
                });
            }
            let area: f64 = lp
                .iter()
                .map(|p| {
                    let a = g.curves[p.curve].shape.area_contribution_m2();
                    if p.reversed { -a } else { a }
                })
                .sum();
            if area < 0.0 {
                lp.reverse();
                for p in &mut lp {
                    p.reversed = !p.reversed;
                }
            }
            loops.push(lp);
        }
        let kind = match id {
            RegionId::Sclera => sclera_kind,
            r if r.is_fluid() => RegionKind::Fluid,
            _ => RegionKind::Solid,
        };
        out.push(GeometryRegion { id, kind, loops });
    }
    Ok(out)
}
