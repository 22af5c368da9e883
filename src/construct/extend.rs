//! `Y abuts X extend;`: before the bodies, Y's surface is continued along
//! its edge tangents on the side facing X until it crosses X's zone
//! ([`crate::geometry::extend`]); the abut then trims it on X's face as
//! usual (construct/interact.rs). So a fault digitised a little short of the
//! one it ends on (the SCEC faults stop 0.7 to 4.5 km short) meets it.
//!
//! The extension is found against X's mid-surface as built, before any cut
//! moves it, and runs past it by X's half-thickness, Y's thickness and a
//! fiftieth of the distance, so that Y's two sheets cross X's whole zone.
//! It must meet X within [`REACH_METRES`] and inside the bounds, else the
//! build stops with E0712 at the relation.

use crate::check::Checked;
use crate::diag::{codes, Diagnostic};
use crate::geometry::extend;
use crate::geometry::nurbs::Surface;
use crate::model::{Fault, Net, RelationId, Units};

/// Farthest an extension may run, in metres (the SCEC faults stop at most
/// 4.5 km short of the fault they end on).
pub const REACH_METRES: f64 = 10_000.0;

/// Most samples per direction of X's mid-surface that the extension is cast
/// against (finer adds time, not accuracy worth having at these lengths).
const TARGET_SAMPLES: u32 = 128;

/// What an extension added: the relation, and the largest distance a line
/// of the net ran from Y's edge to X's mid-surface.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Extension {
    pub relation: RelationId,
    pub length: f64,
}

/// The reach in model units.
fn reach_limit(units: Units) -> f64 {
    match units {
        Units::Metres => REACH_METRES,
        Units::Feet => REACH_METRES / 0.3048,
    }
}

/// Extends, in relation order, every fault of an `abuts ... extend` in
/// `surfaces` (construction order). Each relation reads only the two
/// surfaces as they are then, so the result depends only on the model.
pub(super) fn extend_all(
    checked: &Checked,
    surfaces: &mut [Surface],
) -> Result<Vec<Extension>, Vec<Diagnostic>> {
    let model = checked.model();
    let (mut done, mut errors) = (Vec::new(), Vec::new());
    for (id, r) in model.relations() {
        if !r.extend {
            continue;
        }
        let (y, x) = (checked.plan.rank[r.younger], checked.plan.rank[r.older]);
        let (younger, older) = (model.fault(r.younger), model.fault(r.older));
        let (nu, nv) = older.resolution;
        let target = surfaces[x].grid(
            nu.min(TARGET_SAMPLES) as usize,
            nv.min(TARGET_SAMPLES) as usize,
            false,
        );
        let limit = reach_limit(model.frame.units);
        let bounds = model.frame.bounds;
        let Some(reach) = extend::reach(&surfaces[y], &target, limit, bounds.as_ref()) else {
            errors.push(unreached(checked, id, younger, older, limit));
            continue;
        };
        let largest = reach.largest();
        if largest <= 0.0 {
            // Already across X: the abut trims it as it is.
            done.push(Extension {
                relation: id,
                length: 0.0,
            });
            continue;
        }
        let tol = model.frame.tolerance;
        let margin =
            |h: f64| 0.5 * older.thickness + younger.thickness + (0.02 * h).max(10.0 * tol);
        let lengths: Vec<f64> = reach.lengths.iter().map(|&h| h + margin(h)).collect();
        match extend::extend(&surfaces[y], reach.edge, &lengths) {
            Ok(s) => {
                surfaces[y] = s;
                done.push(Extension {
                    relation: id,
                    length: largest,
                });
            }
            Err(e) => errors.push(
                Diagnostic::error(
                    codes::SURFACE_FAILED,
                    format!("fault `{}` cannot be extended", younger.name),
                )
                .primary(checked.spans().relations[id.index()], e.to_string()),
            ),
        }
    }
    if errors.is_empty() {
        Ok(done)
    } else {
        Err(errors)
    }
}

fn unreached(checked: &Checked, id: RelationId, y: &Fault, x: &Fault, limit: f64) -> Diagnostic {
    let units = checked.model().frame.units.symbol();
    Diagnostic::error(
        codes::EXTEND_UNREACHED,
        format!("`{}` extended does not reach `{}`", y.name, x.name),
    )
    .primary(
        checked.spans().relations[id.index()],
        format!("no edge of `{}` meets `{}` along its tangents", y.name, x.name),
    )
    .with_note(format!(
        "an extension runs straight on from an edge of the fault, at most {limit} {units} and inside the bounds"
    ))
    .with_help(format!(
        "check that `{}` faces `{}`, or draw `{}` nearer to it and drop `extend`",
        y.name, x.name, y.name
    ))
}

/// The samples along u and v of `fault`'s surface `s`: its resolution, and
/// as many more in a direction as an extension grew the parameter domain
/// there (the domain of an unextended surface is its knots' as given, else
/// [0, 1]). An extension at most doubles the domain, and the samples added
/// per direction are capped at three times the count's intervals, so this
/// stays within what the memory budget counted (check/budget.rs).
pub(super) fn samples(fault: &Fault, s: &Surface) -> (usize, usize) {
    let (nu, nv) = (fault.resolution.0 as usize, fault.resolution.1 as usize);
    let given = |k: &Option<Vec<f64>>| {
        k.as_ref()
            .and_then(|k| Some((*k.first()?, *k.last()?)))
            .unwrap_or((0.0, 1.0))
    };
    let (du, dv) = match &fault.net {
        Net::Control {
            knots_u, knots_v, ..
        } => (given(knots_u), given(knots_v)),
        Net::Through { .. } => ((0.0, 1.0), (0.0, 1.0)),
    };
    let more = |n: usize, (a, b): (f64, f64), (c, d): (f64, f64)| {
        let ratio = (d - c) / (b - a);
        if ratio.is_nan() || ratio <= 1.0 + 1e-9 {
            return n;
        }
        let added = ((n - 1) as f64 * (ratio - 1.0) - 1e-9).ceil() as usize;
        n + added.min(3 * (n - 1))
    };
    (more(nu, du, s.domain_u()), more(nv, dv, s.domain_v()))
}
