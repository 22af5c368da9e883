//! The abstract syntax tree: what the text says, with a byte span on every node.
//!
//! The AST is faithful to the source, not yet checked: properties are kept as a
//! list in source order (duplicates included) so that the model stage can report
//! them, numbers keep their literal text so that `fmt` never rewrites a value,
//! and comments are kept beside the items so that `fmt` can put them back.

use crate::diag::Span;

/// A whole `.fault` file.
#[derive(Clone, Debug, PartialEq)]
pub struct File {
    pub items: Vec<Item>,
    /// Every comment in source order, with its span (including `//` or `/* */`).
    pub comments: Vec<Comment>,
}

/// A comment as written.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Comment {
    pub span: Span,
    /// The full text, delimiters included.
    pub text: String,
    pub kind: CommentKind,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CommentKind {
    Line,
    Block,
}

/// A name: fault or profile identifier, or a keyword argument such as units.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Ident {
    pub name: String,
    pub span: Span,
}

/// A number literal. `value` is what `str::parse::<f64>` gives, so a literal that
/// overflows is `inf` here and reported by the model stage.
#[derive(Clone, Debug, PartialEq)]
pub struct Number {
    pub value: f64,
    pub text: String,
    pub span: Span,
}

/// A string literal; `value` is unescaped.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct StrLit {
    pub value: String,
    pub span: Span,
}

/// `(x, y, z)`.
#[derive(Clone, Debug, PartialEq)]
pub struct Point3 {
    pub x: Number,
    pub y: Number,
    pub z: Number,
    pub span: Span,
}

/// `(x, y)`.
#[derive(Clone, Debug, PartialEq)]
pub struct Point2 {
    pub x: Number,
    pub y: Number,
    pub span: Span,
}

/// `nu x nv`, as in `resolution 160 x 80` or `degree 3 x 3`.
#[derive(Clone, Debug, PartialEq)]
pub struct Pair {
    pub u: Number,
    pub v: Number,
    pub span: Span,
}

/// `250 m`, as in `resolution 250 m;`: a sample spacing in the model's units.
#[derive(Clone, Debug, PartialEq)]
pub struct Spacing {
    pub value: Number,
    /// `m` or `ft` as written.
    pub unit: Ident,
    pub span: Span,
}

/// A top-level item.
#[derive(Clone, Debug, PartialEq)]
pub enum Item {
    Model(ModelBlock),
    Fault(FaultBlock),
    Relation(Relation),
    Profile(ProfileBlock),
    /// `excavation NAME { box ...; }` or `tunnel NAME { axis {..} section ..; }`.
    Excavation(ExcavationBlock),
}

impl Item {
    pub fn span(&self) -> Span {
        match self {
            Item::Model(m) => m.span,
            Item::Fault(f) => f.span,
            Item::Relation(r) => r.span,
            Item::Profile(p) => p.span,
            Item::Excavation(e) => e.span,
        }
    }
}

/// `model "name" { ... }`; the name is optional.
#[derive(Clone, Debug, PartialEq)]
pub struct ModelBlock {
    pub name: Option<StrLit>,
    pub props: Vec<ModelProp>,
    /// The `model` keyword.
    pub keyword: Span,
    pub span: Span,
}

/// One statement of a `model` block.
#[derive(Clone, Debug, PartialEq)]
pub struct ModelProp {
    pub kind: ModelPropKind,
    /// The whole statement, `;` included.
    pub span: Span,
}

#[derive(Clone, Debug, PartialEq)]
pub enum ModelPropKind {
    /// `units m;` (the identifier as written; checked later).
    Units(Ident),
    /// `crs "EPSG:4547";`
    Crs(StrLit),
    /// `bounds (x, y, z) to (x, y, z);`
    Bounds(Point3, Point3),
    /// `resolution 160 x 80;`
    Resolution(Pair),
    /// `resolution 250 m;`: the default sample spacing of every fault.
    Spacing(Spacing),
    /// `tolerance 0.001;`
    Tolerance(Number),
    /// `origin (x, y, z);` (extension: where glTF positions are measured from)
    Origin(Point3),
}

/// `fault name { ... }`.
#[derive(Clone, Debug, PartialEq)]
pub struct FaultBlock {
    pub name: Ident,
    pub props: Vec<FaultProp>,
    pub keyword: Span,
    pub span: Span,
}

/// One statement of a `fault` block.
#[derive(Clone, Debug, PartialEq)]
pub struct FaultProp {
    pub kind: FaultPropKind,
    pub span: Span,
}

#[derive(Clone, Debug, PartialEq)]
pub enum FaultPropKind {
    Label(StrLit),
    Degree(Pair),
    Thickness(Number),
    Slip(Point3),
    Color(StrLit),
    Resolution(Pair),
    /// `resolution 250 m;`: samples chosen from the surface's length.
    Spacing(Spacing),
    /// `control { rows }`: the control net.
    Control(Net),
    /// `through { rows }`: points the surface interpolates.
    Through(Net),
    /// `knots u ...;` or `knots v ...;`
    Knots(Knots),
    /// `points { ... }`, `points "f";`, `sticks "f";` or `tsurf "f";`:
    /// interpretation data the surface is fitted to.
    Data(Data),
    /// `fit 8 x 6;`: the size of the fitted control net.
    Fit(Pair),
    /// `sigma 0.5;`: the pick uncertainty of the data, in model units.
    Sigma(Number),
    /// `select "F31";`: which fault or object of a data file.
    Select(StrLit),
    /// `extent hull 500;`, `extent hull;` or `extent full;`: where a fitted
    /// fault ends.
    Extent(Extent),
}

/// `extent ...;` of a fitted fault.
#[derive(Clone, Debug, PartialEq)]
pub struct Extent {
    /// The `extent` keyword.
    pub keyword: Span,
    pub kind: ExtentKind,
    /// `hull` or `full`.
    pub kind_span: Span,
}

#[derive(Clone, Debug, PartialEq)]
pub enum ExtentKind {
    /// The data's outline grown by a margin in model units (`None`: one
    /// sample spacing).
    Hull(Option<Number>),
    /// The whole parameter rectangle of the fit.
    Full,
}

/// Which reader a data file goes through.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DataFormat {
    Points,
    Sticks,
    Tsurf,
    Trace,
    Strokes,
}

impl DataFormat {
    /// The keyword as written.
    pub fn keyword(self) -> &'static str {
        match self {
            DataFormat::Points => "points",
            DataFormat::Sticks => "sticks",
            DataFormat::Tsurf => "tsurf",
            DataFormat::Trace => "trace",
            DataFormat::Strokes => "strokes",
        }
    }
}

/// Where the data are: inline points or a file (path relative to the model
/// file).
#[derive(Clone, Debug, PartialEq)]
pub enum DataBody {
    Inline(Vec<NetPoint>),
    File(StrLit),
    /// `trace { (x, y) ... } dip 65 dipdir 120 to -12000;`
    Trace(Trace),
    /// `strokes { (x, y, z) ...; ... }`: one polyline per row.
    Strokes(Net),
}

/// A map trace and the dip it is swept down.
#[derive(Clone, Debug, PartialEq)]
pub struct Trace {
    pub points: Vec<TracePoint>,
    /// The braces around the points.
    pub set: Span,
    /// Degrees from horizontal.
    pub dip: Number,
    /// Degrees clockwise from north.
    pub dipdir: Number,
    /// The elevation the trace is swept down to.
    pub to: Number,
}

/// A trace vertex: on the map (at the top of the bounds) or with its elevation.
#[derive(Clone, Debug, PartialEq)]
pub enum TracePoint {
    Map(Point2),
    At(Point3),
}

impl TracePoint {
    pub fn span(&self) -> Span {
        match self {
            TracePoint::Map(p) => p.span,
            TracePoint::At(p) => p.span,
        }
    }
}

/// A data statement.
#[derive(Clone, Debug, PartialEq)]
pub struct Data {
    pub format: DataFormat,
    pub body: DataBody,
    pub keyword: Span,
    /// The whole statement.
    pub span: Span,
}

/// A grid of points, one row per `;`-terminated statement.
#[derive(Clone, Debug, PartialEq)]
pub struct Net {
    pub rows: Vec<NetRow>,
    /// The `control` or `through` keyword.
    pub keyword: Span,
    pub span: Span,
}

/// One row of a net: the points along v at one u index.
#[derive(Clone, Debug, PartialEq)]
pub struct NetRow {
    pub points: Vec<NetPoint>,
    pub span: Span,
}

/// A point of a net with its optional weight `w 2.0`.
#[derive(Clone, Debug, PartialEq)]
pub struct NetPoint {
    pub point: Point3,
    pub weight: Option<Number>,
    pub span: Span,
}

/// Which parameter direction a `knots` statement is for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Direction {
    U,
    V,
}

/// `knots u 0 0 0 0 1 1 1 1;`
#[derive(Clone, Debug, PartialEq)]
pub struct Knots {
    pub direction: Direction,
    /// The `u` or `v`.
    pub direction_span: Span,
    pub values: Vec<Number>,
}

/// `Y cuts X small slip (..);`, `Y abuts X;`, `Y after X;`: younger first.
#[derive(Clone, Debug, PartialEq)]
pub struct Relation {
    pub younger: Ident,
    pub kind: RelationKind,
    /// The verb (`cuts`, `abuts`, `after`).
    pub verb: Span,
    pub older: Ident,
    pub span: Span,
}

#[derive(Clone, Debug, PartialEq)]
pub enum RelationKind {
    Cuts {
        mode: Option<(CutMode, Span)>,
        slip: Option<Point3>,
    },
    Abuts,
    /// `Y abuts X extend;`: Y is first extended along its tangent
    /// continuation until it meets X. The span is the `extend` keyword.
    AbutsExtend(Span),
    After,
}

/// How the younger fault displaces the older one.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum CutMode {
    Small,
    Large,
}

/// `profile name { ... }`.
#[derive(Clone, Debug, PartialEq)]
pub struct ProfileBlock {
    pub name: Ident,
    pub props: Vec<ProfileProp>,
    pub keyword: Span,
    pub span: Span,
}

#[derive(Clone, Debug, PartialEq)]
pub struct ProfileProp {
    pub kind: ProfilePropKind,
    pub span: Span,
}

#[derive(Clone, Debug, PartialEq)]
pub enum ProfilePropKind {
    /// `elevation 135;`
    Elevation(Number),
    /// `section (x0, y0) to (x1, y1);`
    Section(Point2, Point2),
    /// `exaggeration 2;` (vertical sections only)
    Exaggeration(Number),
}

/// Which keyword opened an excavation block.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ExcavationKeyword {
    /// `excavation`: a box-shaped cavern.
    Excavation,
    /// `tunnel`: a section swept along an axis.
    Tunnel,
}

impl ExcavationKeyword {
    pub fn text(self) -> &'static str {
        match self {
            ExcavationKeyword::Excavation => "excavation",
            ExcavationKeyword::Tunnel => "tunnel",
        }
    }
}

/// `excavation NAME { ... }` or `tunnel NAME { ... }`.
#[derive(Clone, Debug, PartialEq)]
pub struct ExcavationBlock {
    pub kind: ExcavationKeyword,
    pub name: Ident,
    pub props: Vec<ExcavationProp>,
    pub keyword: Span,
    pub span: Span,
}

#[derive(Clone, Debug, PartialEq)]
pub struct ExcavationProp {
    pub kind: ExcavationPropKind,
    /// The whole statement.
    pub span: Span,
}

#[derive(Clone, Debug, PartialEq)]
pub enum ExcavationPropKind {
    /// `box (x, y, z) size (length, width, height) azimuth a;` (boxed: the
    /// largest statement by far).
    Box(Box<BoxLit>),
    /// `axis { (x, y, z) ... }`
    Axis {
        points: Vec<Point3>,
        /// The `axis` keyword.
        keyword: Span,
    },
    /// `section circle 6;`, `section horseshoe 8 x 9;`, `section rectangle 8 x 9;`
    Section(ShapeLit),
    Label(StrLit),
    Color(StrLit),
}

/// A cavern's `box` statement.
#[derive(Clone, Debug, PartialEq)]
pub struct BoxLit {
    pub centre: Point3,
    pub size: Point3,
    pub azimuth: Option<Number>,
}

/// A tunnel's cross-section as written.
#[derive(Clone, Debug, PartialEq)]
pub enum ShapeLit {
    /// `circle D`: the diameter.
    Circle(Number),
    /// `horseshoe W x H`
    Horseshoe(Pair),
    /// `rectangle W x H`
    Rectangle(Pair),
}

impl ShapeLit {
    pub fn keyword(&self) -> &'static str {
        match self {
            ShapeLit::Circle(_) => "circle",
            ShapeLit::Horseshoe(_) => "horseshoe",
            ShapeLit::Rectangle(_) => "rectangle",
        }
    }
}
