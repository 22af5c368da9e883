//! The memory budget of a build: how much memory a checked model will need at
//! its peak, estimated from its samples and relations before anything is
//! built, so that a resolution the checker accepts is refused with a located
//! error instead of ending in an allocation abort.
//!
//! The estimate is an upper bound on the peak resident memory of a release
//! build, linear in the samples:
//!
//! ```text
//! peak = BASE_BYTES + sum over faults of
//!        BYTES_PER_FAULT + S * (1 + PART_COPY_SHARE / 100 * c)
//! S    = u * v * sheets * extended_share(e) * BYTES_PER_SHEET_SAMPLE
//! ```
//!
//! for a fault at `u x v` samples with `sheets` 1 (a bare surface) or 2 (a
//! fault zone, thickness > 0), `c` relations that cut or abut it and `e`
//! extensions (`abuts ... extend`, [`extended_share`]).
//!
//! One sheet sample is one mesh vertex and two triangles. What the build
//! holds of it at its peak (the consistency checks on all the bodies, or
//! the validity check's overlap measurement on all the parts):
//!
//! - the body: f64 position and normal, 48 bytes a vertex, and 12 bytes a
//!   u32 triangle: 72 bytes;
//! - the box trees of the consistency checks, or of the overlap measurement
//!   (a node of 56 bytes and its 40-byte slab per one or two triangles):
//!   about 115 bytes;
//! - the sampled mid-surface, 48 bytes a sample (24 a sheet sample of a
//!   fault zone): since session 7 held only while the interactions and the
//!   blocks run (`construct/grids.rs`), not through the checks' peaks.
//!
//! The glb (f32 positions and normals, 24 bytes a vertex, 12 a triangle) is
//! not held: it is streamed to its temporary file (`emit::outputs_streaming`),
//! so the outputs cost a few tens of megabytes beside the parts.
//!
//! Fitted on the peaks measured (`/usr/bin/time -f %M`, the points in
//! tests/budget.rs): 200 to 210 bytes a sheet sample, with `c` counted at a
//! quarter of that each (a cut or an abut makes the pieces of a part while
//! the part is held, and a large cut a moved copy of it); the constants
//! below are those times a margin of about 1.5. The estimate stays above
//! every measured peak, by 1.2x to 1.6x on the paper network, on 100 and
//! 200 generated faults, and 2.4x on 1,000 generated faults at 40 x 30
//! (their peak is the consistency sweep front, not every sample). 1,000 at
//! 160 x 80 without relations now peak at about 2.35 GB (4.9 GB when the
//! constants were fitted), 3.3x under the estimate (7.8 GB); the constants
//! are kept until the same network with relations is measured to its end
//! after the session-7 changes (tests/budget.rs).
//! 10,000 generated faults at 40 x 30 with relations are estimated at 10.4
//! GB (19.4 GB before; the last measured peak was 5 to 6 GB), so a machine
//! with 11 GB available builds them.
//!
//! Pure: the limit (available memory, `--max-memory`) is the caller's.

use crate::diag::codes;
use crate::diag::{Diagnostic, Span};
use crate::model::{FaultId, Model, RelationKind, SampleSpacing, RESOLUTION_RANGE};
use crate::syntax::ast;

/// Bytes per sample per sheet of a fault body (margin included).
pub const BYTES_PER_SHEET_SAMPLE: u64 = 300;

/// Of a fault's own cost, what each relation that cuts or abuts it adds
/// (the pieces and moved copies a cut makes while the part is held), in
/// percent.
pub const PART_COPY_SHARE: u64 = 25;

/// Bytes per fault whatever its resolution (margin included): its surface,
/// the projector over its samples, its entries in the pair lists.
pub const BYTES_PER_FAULT: u64 = 96 << 10;

/// The process, the model and the thread pools (margin included).
pub const BASE_BYTES: u64 = 16 << 20;

/// What a model is expected to need.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Estimate {
    /// The estimated peak, in bytes.
    pub bytes: u64,
    /// The fault that costs the most (ties: the first by name); `None` for a
    /// model without faults.
    pub costliest: Option<FaultId>,
}

/// Estimates the peak memory of building `model`.
pub fn estimate(model: &Model) -> Estimate {
    estimate_with(model, |r| r)
}

/// The estimate with every fault's resolution passed through `scale`.
fn estimate_with(model: &Model, scale: impl Fn((u32, u32)) -> (u32, u32)) -> Estimate {
    let mut copies = vec![0u64; model.faults.len()];
    let mut extends = vec![0u32; model.faults.len()];
    for r in &model.relations {
        if !matches!(r.kind, RelationKind::After) {
            copies[r.older.index()] += 1;
        }
        if r.extend {
            extends[r.younger.index()] += 1;
        }
    }
    let mut bytes = BASE_BYTES;
    let mut costliest: Option<(u64, FaultId)> = None;
    for (i, f) in model.faults.iter().enumerate() {
        let (u, v) = scale(f.resolution);
        let sheets: u64 = if f.thickness > 0.0 { 2 } else { 1 };
        let own = u64::from(u) * u64::from(v) * sheets * BYTES_PER_SHEET_SAMPLE;
        let own = own.saturating_mul(extended_share(extends[i]));
        let parts = own
            .saturating_mul(copies[i])
            .saturating_mul(PART_COPY_SHARE)
            / 100;
        let cost = BYTES_PER_FAULT.saturating_add(own).saturating_add(parts);
        bytes = bytes.saturating_add(cost);
        if costliest.is_none_or(|(c, _)| cost > c) {
            costliest = Some((cost, FaultId(i as u32)));
        }
    }
    Estimate {
        bytes,
        costliest: costliest.map(|(_, id)| id),
    }
}

/// How many times its own samples a fault may have once extended
/// (`abuts ... extend`): each extension at most doubles the count along the
/// extended direction, and all of them together at most quadruple it
/// (construct/extend.rs), so one extension doubles the samples, two
/// quadruple them, and no number of them gives more than 16 times.
pub fn extended_share(extensions: u32) -> u64 {
    1u64.checked_shl(extensions).unwrap_or(u64::MAX).min(16)
}

/// Where a limit on memory comes from, for the message.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LimitSource {
    /// The memory the system reports available.
    Available,
    /// A limit the user gave (`--max-memory`).
    Given,
}

/// A limit on the memory a build may use.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Limit {
    pub bytes: u64,
    pub source: LimitSource,
}

/// The largest resolution for the costliest fault such that the model fits
/// in `limit` when every fault's resolution is scaled down by the same factor
/// (at least 2 x 2); `None` if even that does not fit.
pub fn fitting_resolution(model: &Model, limit: u64) -> Option<(u32, u32)> {
    let id = estimate(model).costliest?;
    let scaled = |s: f64| {
        move |(u, v): (u32, u32)| {
            let min = *RESOLUTION_RANGE.start() as f64;
            let at = |n: u32| (f64::from(n) * s).floor().max(min) as u32;
            (at(u), at(v))
        }
    };
    if estimate_with(model, scaled(0.0)).bytes > limit {
        return None;
    }
    // The estimate grows with the factor: bisect for the largest that fits.
    let (mut lo, mut hi) = (0.0_f64, 1.0_f64);
    for _ in 0..48 {
        let mid = 0.5 * (lo + hi);
        if estimate_with(model, scaled(mid)).bytes <= limit {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    Some(scaled(lo)(model.faults[id.index()].resolution))
}

/// Checks the estimate against `limit`: an error with code E0313, located at
/// the `resolution` that sets the costliest fault's samples (its own, else
/// the model's, else the `model` keyword, else the fault's name), giving the
/// estimate, the limit and a resolution that would fit.
pub fn check(
    model: &Model,
    file: Option<&ast::File>,
    fault_spans: &[Span],
    limit: Limit,
) -> Result<Estimate, Box<Diagnostic>> {
    let est = estimate(model);
    if est.bytes <= limit.bytes {
        return Ok(est);
    }
    let fault = est.costliest.map(|id| &model.faults[id.index()]);
    let own = fault
        .zip(file)
        .and_then(|(f, file)| fault_resolution(file, &f.name));
    let span = own
        .or_else(|| file.and_then(model_resolution))
        .or_else(|| {
            est.costliest
                .and_then(|id| fault_spans.get(id.index()).copied())
        })
        .unwrap_or_default();
    let source = match limit.source {
        LimitSource::Available => "the memory available",
        LimitSource::Given => "the limit given with --max-memory",
    };
    let mut d = Diagnostic::error(
        codes::MEMORY_BUDGET,
        "building this model would need more memory than it may use",
    )
    .primary(
        span,
        match fault {
            Some(f) => format!(
                "fault `{}` at {} x {} costs the most",
                f.name, f.resolution.0, f.resolution.1
            ),
            None => "this model".to_string(),
        },
    )
    .with_note(format!(
        "the build is estimated to need up to {}; {source} is {}",
        size(est.bytes),
        size(limit.bytes)
    ));
    d = match (fault, fitting_resolution(model, limit.bytes)) {
        (Some(f), Some((u, v))) => d.with_help(format!(
            "`resolution {};` in {} (and the other resolutions lowered in proportion) would fit",
            match f.spacing {
                Some(s) => spacing_for(s, (u, v), model.frame.units.symbol()),
                None => format!("{u} x {v}"),
            },
            match own {
                Some(_) => format!("fault `{}`", f.name),
                None => "the model".to_string(),
            }
        )),
        _ => d.with_help("no resolution fits: free memory or raise --max-memory"),
    };
    Err(Box::new(d))
}

/// `250 m`: the spacing that gives a fault about `counts` samples, the
/// coarser of the two directions, rounded up.
fn spacing_for(s: SampleSpacing, (u, v): (u32, u32), units: &str) -> String {
    let per = |length: f64, n: u32| length / f64::from(n.max(2) - 1);
    let spacing = per(s.lengths.0, u).max(per(s.lengths.1, v)).max(s.spacing);
    format!("{} {units}", crate::model::spacing::round_up(spacing))
}

/// The span of a fault's own `resolution` statement.
fn fault_resolution(file: &ast::File, name: &str) -> Option<Span> {
    file.items.iter().find_map(|i| match i {
        ast::Item::Fault(f) if f.name.name == name => f.props.iter().find_map(|p| match p.kind {
            ast::FaultPropKind::Resolution(_) | ast::FaultPropKind::Spacing(_) => Some(p.span),
            _ => None,
        }),
        _ => None,
    })
}

/// The span of the model's `resolution` statement, else of the `model` keyword.
fn model_resolution(file: &ast::File) -> Option<Span> {
    file.items.iter().find_map(|i| match i {
        ast::Item::Model(m) => Some(
            m.props
                .iter()
                .find_map(|p| match p.kind {
                    ast::ModelPropKind::Resolution(_) | ast::ModelPropKind::Spacing(_) => {
                        Some(p.span)
                    }
                    _ => None,
                })
                .unwrap_or(m.keyword),
        ),
        _ => None,
    })
}

/// Bytes in binary units with one decimal (`1.5 GB`), as `--max-memory` reads them.
pub fn size(bytes: u64) -> String {
    const UNITS: [(&str, u64); 3] = [("GB", 1 << 30), ("MB", 1 << 20), ("KB", 1 << 10)];
    for (unit, scale) in UNITS {
        if bytes >= scale {
            return format!("{:.1} {unit}", bytes as f64 / scale as f64);
        }
    }
    format!("{bytes} bytes")
}
