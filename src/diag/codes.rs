//! The catalogue of diagnostic codes. A code, once published, keeps its meaning.
//!
//! Ranges: E01xx syntax, E02xx names, E03xx values, E04xx control nets and knots,
//! E05xx the precedence graph, W.. warnings in the same ranges, N.. notes,
//! E06xx/W06xx geometry, W07xx fault interactions, E08xx/W08xx interpretation
//! data files and fitting.

/// Syntax error: the text does not follow the grammar.
pub const SYNTAX: &str = "E0101";
/// A string literal holds an escape other than `\"` and `\\`.
pub const BAD_ESCAPE: &str = "E0102";
/// A number literal is not a finite f64 (e.g. `1e999`).
pub const NOT_FINITE: &str = "E0103";
/// The same property is given twice in one block.
pub const DUPLICATE_PROPERTY: &str = "E0104";
/// More than one `model` item.
pub const DUPLICATE_MODEL: &str = "E0105";
/// A property that does not belong in this block (e.g. `knots` with `through`).
pub const MISPLACED_PROPERTY: &str = "E0106";
/// The file is not valid UTF-8 (located at the first invalid byte).
pub const NOT_UTF8: &str = "E0107";

/// Two faults with the same name.
pub const DUPLICATE_FAULT: &str = "E0201";
/// Two profiles with the same name.
pub const DUPLICATE_PROFILE: &str = "E0202";
/// A relation names a fault that is not declared.
pub const UNKNOWN_FAULT: &str = "E0203";
/// A relation between a fault and itself.
pub const SELF_RELATION: &str = "E0204";
/// Two relations for the same pair of faults.
pub const DUPLICATE_RELATION: &str = "E0205";

/// Units other than `m` or `ft`.
pub const UNKNOWN_UNITS: &str = "E0301";
/// A colour that is not `#rgb` or `#rrggbb`.
pub const INVALID_COLOR: &str = "E0302";
/// A negative fault-zone thickness.
pub const NEGATIVE_THICKNESS: &str = "E0303";
/// A resolution outside 2..=4096 per direction, or not a whole number; a
/// sample spacing not above 0, or so fine that a count would exceed 4096.
pub const RESOLUTION_RANGE: &str = "E0304";
/// The model would sample more points than [`crate::model::MAX_TOTAL_SAMPLES`].
pub const SAMPLE_CAP: &str = "E0305";
/// Bounds whose min corner is not below the max corner on every axis.
pub const EMPTY_BOUNDS: &str = "E0306";
/// A tolerance that is not > 0.
pub const TOLERANCE_RANGE: &str = "E0307";
/// A weight that is not > 0.
pub const WEIGHT_RANGE: &str = "E0308";
/// A degree outside 1..=7, or not a whole number.
pub const DEGREE_RANGE: &str = "E0309";
/// A section line whose two ends coincide.
pub const ZERO_SECTION: &str = "E0310";
/// A profile without `elevation` or `section`, or with both.
pub const PROFILE_KIND: &str = "E0311";
/// A number out of the range that any model can use (coordinates beyond 1e9).
pub const NUMBER_RANGE: &str = "E0312";
/// The build's estimated peak memory exceeds the memory available or the
/// `--max-memory` limit ([`crate::check::budget`]).
pub const MEMORY_BUDGET: &str = "E0313";
/// `resolution 250 ft;` in a model whose units are metres (or the reverse).
pub const SPACING_UNITS: &str = "E0315";
/// A vertical exaggeration outside [`crate::model::EXAGGERATION_RANGE`], or on
/// a plan.
pub const EXAGGERATION: &str = "E0314";

/// An excavation size, tunnel width, height or diameter that is not above
/// zero, or a horseshoe lower than half its width.
pub const EXCAVATION_SIZE: &str = "E0330";
/// A tunnel axis of fewer than two points (or more than 10,000), with a
/// point repeated, or that turns back on itself.
pub const AXIS_POINTS: &str = "E0331";
/// An excavation without its `box`, or a tunnel without `axis` or `section`.
pub const EXCAVATION_INCOMPLETE: &str = "E0332";
/// An excavation or tunnel that lies wholly outside the bounds.
pub const EXCAVATION_OUTSIDE: &str = "W0330";
/// Two excavations (or tunnels) with the same name.
pub const DUPLICATE_EXCAVATION: &str = "E0230";

/// A fault with neither `control` nor `through`.
pub const NO_NET: &str = "E0401";
/// A fault with both `control` and `through`.
pub const BOTH_NETS: &str = "E0402";
/// Rows of a net with different lengths.
pub const RAGGED_NET: &str = "E0403";
/// Fewer points than the given degree needs.
pub const TOO_FEW_POINTS: &str = "E0404";
/// A knot vector of the wrong length.
pub const KNOT_COUNT: &str = "E0405";
/// A knot vector that decreases somewhere.
pub const KNOT_ORDER: &str = "E0406";
/// A knot vector that is not clamped, or with an interior knot repeated more
/// than the degree.
pub const KNOT_CLAMP: &str = "E0407";
/// Two points of an interpolation grid coincide along a row or column.
pub const COINCIDENT_POINTS: &str = "E0408";

/// The precedence graph has a cycle.
pub const CYCLE: &str = "E0501";

/// A profile that lies (partly) outside the bounds.
pub const PROFILE_OUTSIDE: &str = "W0301";
/// The degree was lowered because the net is small (default degree only).
pub const DEGREE_LOWERED: &str = "N0401";

/// The offset of the fault zone folds over where t/2 exceeds the radius of curvature.
pub const OFFSET_FOLDS: &str = "W0601";
/// A fault lies entirely outside the bounds.
pub const FAULT_OUTSIDE: &str = "W0602";
/// The glb's f32 positions (relative to the origin) can be off by more than
/// the model tolerance.
pub const GLB_PRECISION: &str = "W0604";
/// A fault's surface cannot be built from its net (e.g. the interpolation
/// system through its observed points is singular).
pub const SURFACE_FAILED: &str = "E0603";

/// Two fault bodies cross inside the bounds with no relation between them, or
/// only `after` (which asserts no geometric interaction).
pub const UNRELATED_CROSSING: &str = "W0701";
/// A `cuts` or `abuts` between faults whose bodies do not meet inside the bounds.
pub const RELATION_GAP: &str = "W0702";
/// A cut's slip has a component normal to the cutting fault larger than the tolerance.
pub const SLIP_OFF_FAULT: &str = "W0703";
/// An explicit `small` cut whose slip exceeds the cutting fault's thickness by far.
pub const SMALL_CUT_LARGE_SLIP: &str = "W0704";
/// Two cuts by the same younger fault apply different slips: its
/// hanging-wall block would move two ways and their junction opens.
pub const SLIPS_DIFFER: &str = "W0705";
/// A junction a cut or abut made is opened by a later fault that moved one
/// side of it and not the other (it cuts one of the two faults only).
pub const JUNCTION_OPEN: &str = "W0706";
/// A cutting fault ends inside the fault it cuts: the older fault is
/// dragged along a slit instead of split.
pub const CUT_ENDS_INSIDE: &str = "W0710";
/// Two parts of different faults, as built, overlap by more than the
/// tolerance times their contact area (the final validity check).
pub const PARTS_OVERLAP: &str = "W0720";
/// A part below the sliver floor (tolerance x sample spacing squared x
/// `construct::validity::SLIVER_FACTOR`) was dropped from the output.
pub const SLIVER_DROPPED: &str = "N0601";
/// A cut or abut cannot be built (the part is not a closed surface where the
/// cutting zone crosses it).
pub const CUT_FAILED: &str = "E0711";
/// `Y abuts X extend;` where Y's tangent continuation does not meet X within
/// the reach (10 km and the bounds).
pub const EXTEND_UNREACHED: &str = "E0712";

/// An input file named by the model cannot be read (missing, too large,
/// not UTF-8), or the model has no base directory to find it from.
pub const DATA_UNREADABLE: &str = "E0801";
/// A row of a data file that does not parse (wrong field count, not a
/// number, a header without x, y, z).
pub const DATA_MALFORMED: &str = "E0802";
/// A coordinate in a data file that is not finite or beyond ±1e9.
pub const DATA_NOT_FINITE: &str = "E0803";
/// Too few points for a surface (fewer than three, a stick of one point, a
/// single stick, an empty file).
pub const DATA_TOO_FEW: &str = "E0804";
/// The points lie on a line (or coincide): they span no surface.
pub const DATA_COLLINEAR: &str = "E0805";
/// A TSurf triangle (or atom) names a vertex its object does not define.
pub const DATA_MISSING_VERTEX: &str = "E0806";
/// `select` names nothing in the file, or a file with several faults or
/// objects is used without `select`.
pub const DATA_SELECT: &str = "E0807";
/// A weight or sigma in a data file, or `sigma` / `fit` in the model, out
/// of range.
pub const DATA_VALUE: &str = "E0808";
/// A data file with more points than one fit takes.
pub const DATA_TOO_LARGE: &str = "E0809";
/// A fit that cannot be made (a net too large for the fitter, a singular
/// system).
pub const FIT_FAILED: &str = "E0810";
/// The largest distance of a data point from its fitted surface exceeds
/// the largest expected of that many points (at least three sigma).
pub const FIT_RESIDUAL: &str = "W0801";
/// The fitted surface turns over (an overhanging fault that the projection
/// onto its best-fit plane cannot parameterise).
pub const FIT_FOLDS: &str = "W0802";
/// The robust fit ignored some data points as outliers (beyond twice the
/// largest residual a clean fit of that many points shows).
pub const FIT_OUTLIERS: &str = "W0803";

/// A fault block could not be divided by a fault: the cut of the block by
/// the fault's mid-surface does not close (the block is kept whole).
pub const BLOCK_CUT_FAILED: &str = "W0630";
/// The network is divided into [`crate::construct::blocks::MAX_BLOCKS`]
/// fault blocks or more: the faults after stop dividing.
pub const BLOCKS_CAPPED: &str = "W0631";

/// A `where` query point that is not three finite coordinates (on the
/// command line, or a row of a points file with fewer than three).
pub const QUERY_POINT: &str = "E0811";

/// Every code with a one-line summary, for `faultline explain` and the docs.
pub const ALL: &[(&str, &str)] = &[
    (SYNTAX, "syntax error"),
    (BAD_ESCAPE, "unknown escape in a string"),
    (NOT_FINITE, "number is not finite"),
    (DUPLICATE_PROPERTY, "property given twice"),
    (DUPLICATE_MODEL, "more than one model item"),
    (MISPLACED_PROPERTY, "property not allowed here"),
    (NOT_UTF8, "file is not valid UTF-8"),
    (DUPLICATE_FAULT, "duplicate fault name"),
    (DUPLICATE_PROFILE, "duplicate profile name"),
    (UNKNOWN_FAULT, "unknown fault"),
    (SELF_RELATION, "relation of a fault to itself"),
    (DUPLICATE_RELATION, "two relations for the same pair"),
    (UNKNOWN_UNITS, "unknown units"),
    (INVALID_COLOR, "invalid colour"),
    (NEGATIVE_THICKNESS, "negative thickness"),
    (RESOLUTION_RANGE, "resolution out of range"),
    (SAMPLE_CAP, "too many samples"),
    (EMPTY_BOUNDS, "empty bounds"),
    (TOLERANCE_RANGE, "tolerance not positive"),
    (WEIGHT_RANGE, "weight not positive"),
    (DEGREE_RANGE, "degree out of range"),
    (ZERO_SECTION, "zero-length section line"),
    (
        PROFILE_KIND,
        "profile needs exactly one of elevation and section",
    ),
    (NUMBER_RANGE, "number out of range"),
    (MEMORY_BUDGET, "the build would need too much memory"),
    (SPACING_UNITS, "sample spacing not in the model's units"),
    (
        EXAGGERATION,
        "vertical exaggeration out of range or on a plan",
    ),
    (EXCAVATION_SIZE, "excavation size not above zero"),
    (AXIS_POINTS, "tunnel axis too short, repeated or folded"),
    (
        EXCAVATION_INCOMPLETE,
        "excavation without box, axis or section",
    ),
    (EXCAVATION_OUTSIDE, "excavation outside the bounds"),
    (DUPLICATE_EXCAVATION, "duplicate excavation name"),
    (NO_NET, "fault without control or through"),
    (BOTH_NETS, "fault with both control and through"),
    (RAGGED_NET, "rows of different lengths"),
    (TOO_FEW_POINTS, "too few points for the degree"),
    (KNOT_COUNT, "wrong number of knots"),
    (KNOT_ORDER, "decreasing knot vector"),
    (KNOT_CLAMP, "knot vector not clamped"),
    (COINCIDENT_POINTS, "coincident interpolation points"),
    (CYCLE, "precedence cycle"),
    (PROFILE_OUTSIDE, "profile outside the bounds"),
    (DEGREE_LOWERED, "degree lowered"),
    (OFFSET_FOLDS, "fault-zone offset folds over"),
    (FAULT_OUTSIDE, "fault outside the bounds"),
    (GLB_PRECISION, "glb positions coarser than the tolerance"),
    (SURFACE_FAILED, "surface cannot be built"),
    (UNRELATED_CROSSING, "faults cross without a relation"),
    (RELATION_GAP, "related faults do not meet"),
    (SLIP_OFF_FAULT, "slip not in the cutting fault's plane"),
    (SMALL_CUT_LARGE_SLIP, "small cut with a large slip"),
    (SLIPS_DIFFER, "two cuts of one fault with different slips"),
    (JUNCTION_OPEN, "a later fault opens a junction"),
    (
        CUT_ENDS_INSIDE,
        "a cutting fault ends inside the fault it cuts",
    ),
    (CUT_FAILED, "a cut cannot be built"),
    (
        EXTEND_UNREACHED,
        "an extended fault does not reach the fault it abuts",
    ),
    (PARTS_OVERLAP, "parts of different faults overlap"),
    (SLIVER_DROPPED, "a sliver part was dropped"),
    (DATA_UNREADABLE, "input file cannot be read"),
    (DATA_MALFORMED, "malformed row in a data file"),
    (DATA_NOT_FINITE, "non-finite value in a data file"),
    (DATA_TOO_FEW, "too few points for a surface"),
    (DATA_COLLINEAR, "points on a line"),
    (DATA_MISSING_VERTEX, "triangle names a missing vertex"),
    (DATA_SELECT, "select matches nothing, or is needed"),
    (DATA_VALUE, "data value out of range"),
    (DATA_TOO_LARGE, "too many points in a data file"),
    (FIT_FAILED, "surface fit failed"),
    (FIT_RESIDUAL, "a data point far from its fitted surface"),
    (FIT_FOLDS, "fitted surface folds over"),
    (FIT_OUTLIERS, "fit ignores outlying data points"),
    (BLOCK_CUT_FAILED, "a fault block cannot be divided"),
    (BLOCKS_CAPPED, "too many fault blocks"),
    (QUERY_POINT, "a query point is not three coordinates"),
];
