//! A map trace swept down its dip: the field geologist's fault, a line on the
//! map and a measured dip, as a ruled surface (the trace at the top, the same
//! vertices moved straight down dip to an elevation).

use crate::geometry::vec3::{add, scale};

/// The down-dip unit vector of a plane dipping `dip` degrees towards
/// `dipdir` (degrees clockwise from north, +y): horizontal towards the dip
/// direction by `cos dip`, down by `sin dip`.
pub fn down_dip(dip: f64, dipdir: f64) -> [f64; 3] {
    let (d, a) = (dip.to_radians(), dipdir.to_radians());
    [a.sin() * d.cos(), a.cos() * d.cos(), -d.sin()]
}

/// The swept grid: a row per trace vertex (in trace order, along strike),
/// each `[bottom, top]` (up dip), the bottom at elevation `to`. Every vertex
/// must lie above `to` and `dip` be in (0, 90] (checked by the caller).
pub fn sweep(trace: &[[f64; 3]], dip: f64, dipdir: f64, to: f64) -> Vec<[f64; 3]> {
    let d = down_dip(dip, dipdir);
    let mut grid = Vec::with_capacity(2 * trace.len());
    for &top in trace {
        // Along d the elevation falls by -d[2] per unit length.
        let length = (top[2] - to) / -d[2];
        let mut bottom = add(top, scale(d, length));
        bottom[2] = to;
        grid.push(bottom);
        grid.push(top);
    }
    grid
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_trace_dipping_45_degrees_east_moves_as_far_east_as_down() {
        let g = sweep(&[[0.0, 0.0, 0.0], [0.0, 100.0, 0.0]], 45.0, 90.0, -50.0);
        assert_eq!(g.len(), 4);
        for (k, p) in g.iter().enumerate() {
            let want = if k % 2 == 0 {
                [50.0, 0.0, -50.0]
            } else {
                [0.0, 0.0, 0.0]
            };
            assert!((p[0] - want[0]).abs() < 1e-9 && p[2] == want[2], "{p:?}");
        }
        assert!((g[2][1] - 100.0).abs() < 1e-9);
    }
}
