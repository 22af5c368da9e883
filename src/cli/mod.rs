//! The command line: argument parsing and the commands, over the library.
//!
//! Exit codes: 0 success, 1 the model has errors (or `--check` or `diff`
//! found a difference), 2 usage or I/O errors.

mod commands;
mod locate;
mod memory;
mod progress;
mod report;
mod stale;

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand, ValueEnum};

/// Examples and where to read on, shown by `faultline --help`.
const EXAMPLES: &str = "\
Examples:
  faultline check model.fault            diagnostics only; a one-line summary when it checks
  faultline order --dot model.fault      the precedence graph as Graphviz DOT
  faultline build model.fault -o out     write out/model.glb, one SVG per profile, the manifest
  faultline build --check model.fault    are the files in out/ up to date? (for CI)
  faultline fmt --check *.fault          which files are not in the canonical layout
  faultline diff old.fault new.fault     what changed in the interpretation
  faultline where model.fault 120 80 -35 the fault block of a point, the nearest fault, the zone
  faultline where model.fault --points picks.csv   the same for every point of a file

Exit status: 0 success, 1 the model has errors (or a --check or diff found a
difference), 2 usage or I/O errors.

A first model in ten minutes: docs/tutorial.md. The language: docs/language.md.
Every diagnostic code: docs/diagnostics.md.";

/// faultline: compile geological fault networks (.fault) into NURBS fault bodies.
#[derive(Debug, Parser)]
#[command(
    name = "faultline",
    version,
    about,
    after_help = "Examples and exit status: faultline --help. Docs: docs/tutorial.md, docs/language.md.",
    after_long_help = EXAMPLES
)]
pub struct Cli {
    /// How diagnostics are printed.
    #[arg(long, value_enum, global = true, default_value_t = MessageFormat::Human)]
    pub message_format: MessageFormat,
    /// When to colour diagnostics.
    #[arg(long, value_enum, global = true, default_value_t = Color::Auto)]
    pub color: Color,
    /// No summary line on success and no "wrote" lines: stderr carries only
    /// diagnostics and errors.
    #[arg(short, long, global = true)]
    pub quiet: bool,
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum MessageFormat {
    /// Like rustc: file:line:col, the source line, carets.
    Human,
    /// One JSON object per diagnostic per line.
    Json,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum Color {
    /// Colour when stderr is a terminal and NO_COLOR is not set.
    Auto,
    /// Always colour (ANSI escapes).
    Always,
    /// Never colour.
    Never,
}

/// A name `build --format` accepts.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum FormatArg {
    /// The 3-D scene (.glb, or .gltf + .bin with --gltf).
    Glb,
    /// One SVG per profile.
    Svg,
    /// The review document (.manifest.ron), hashing the other outputs.
    Manifest,
    /// GOCAD TSurf (.ts).
    Ts,
    /// Legacy VTK 3.0 (.vtk).
    Vtk,
    /// Wavefront OBJ (.obj + .mtl).
    Obj,
    /// AutoCAD DXF R12 (.dxf).
    Dxf,
    /// The viewer: one self-contained HTML page (.html) that works offline.
    Html,
    /// Every format above.
    All,
}

impl FormatArg {
    const DEFAULT: [FormatArg; 3] = [FormatArg::Glb, FormatArg::Svg, FormatArg::Manifest];

    /// The back end's formats this name stands for.
    fn formats(self) -> &'static [crate::emit::Format] {
        use crate::emit::Format;
        match self {
            FormatArg::Glb => &[Format::Glb],
            FormatArg::Svg => &[Format::Svg],
            FormatArg::Manifest => &[Format::Manifest],
            FormatArg::Ts => &[Format::Ts],
            FormatArg::Vtk => &[Format::Vtk],
            FormatArg::Obj => &[Format::Obj],
            FormatArg::Dxf => &[Format::Dxf],
            FormatArg::Html => &[Format::Html],
            FormatArg::All => &Format::ALL,
        }
    }
}

#[derive(Debug, Subcommand)]
pub enum Command {
    /// Check models and print their diagnostics.
    ///
    /// For each model without errors, a one-line summary (faults, relations,
    /// warnings) goes to stderr; `--quiet` and JSON mode leave it out.
    Check {
        /// The .fault files to check.
        #[arg(required = true)]
        files: Vec<PathBuf>,
    },
    /// Print the construction order, one fault per line.
    Order {
        /// The .fault file.
        file: PathBuf,
        /// Print the precedence graph as Graphviz DOT instead.
        #[arg(long)]
        dot: bool,
    },
    /// Build every fault body and write the outputs.
    ///
    /// The outputs are a .glb (or .gltf + .bin), one SVG per profile and the
    /// manifest, written only when the whole build succeeded; then a one-line
    /// summary (faults, relations, parts, warnings, time) goes to stderr.
    Build {
        /// The .fault file; the outputs are named after its stem.
        file: PathBuf,
        /// Output directory.
        #[arg(short = 'o', long = "out-dir", default_value = "out")]
        out_dir: PathBuf,
        /// Write .gltf + .bin instead of .glb.
        #[arg(long)]
        gltf: bool,
        /// The outputs to write, comma-separated (`all`: every one); docs/formats.md
        /// describes the exchange formats.
        #[arg(long, value_enum, value_delimiter = ',', default_values_t = FormatArg::DEFAULT)]
        format: Vec<FormatArg>,
        /// Build in memory and compare with the files in the output directory:
        /// list those missing or different, exit 1 if any; write nothing.
        #[arg(long)]
        check: bool,
        /// Print the time each stage took (to stderr).
        #[arg(long)]
        timings: bool,
        /// Refuse (E0313) a model whose build is estimated to need more
        /// memory than this (KB, MB, GB or K, M, G; e.g. 2GB). The memory
        /// available is always a limit.
        #[arg(long, value_name = "SIZE", value_parser = memory::parse_size)]
        max_memory: Option<u64>,
    },
    /// Build a model's viewer page and open it in the browser.
    ///
    /// Writes `<stem>.html` (as `build --format html`: one self-contained
    /// page that works offline) to the output directory, then opens it with
    /// the system's opener (xdg-open, open, start) unless `--no-open`.
    View {
        /// The .fault file; the page is named after its stem.
        file: PathBuf,
        /// Output directory.
        #[arg(short = 'o', long = "out-dir", default_value = "out")]
        out_dir: PathBuf,
        /// Write the page but do not open it.
        #[arg(long)]
        no_open: bool,
    },
    /// What changed from one model to another.
    ///
    /// Faults, relations, order, profiles, and each part's volume and area
    /// (docs/diff.md). Exit 0 when the models are equivalent, 1 when they
    /// differ (or one has errors).
    Diff {
        /// The model before.
        old: PathBuf,
        /// The model after.
        new: PathBuf,
    },
    /// Which fault block each point lies in, the nearest fault and the
    /// distance to it, and the fault zone it lies inside.
    ///
    /// The model is built in memory (nothing is written). One point as
    /// `X Y Z`, or every point of a file with `--points` (a header naming
    /// `x`, `y`, `z` and optionally `id`, or `x y z` rows). Prints
    /// tab-separated columns with a header, or one JSON object per point
    /// with `--message-format json` (docs/blocks.md).
    Where {
        /// The .fault file.
        file: PathBuf,
        /// The point's coordinates, in the model's units.
        #[arg(value_name = "X Y Z", allow_negative_numbers = true)]
        coords: Vec<String>,
        /// A file of points (CSV or whitespace-separated) instead.
        #[arg(long, value_name = "FILE", conflicts_with = "coords")]
        points: Option<PathBuf>,
    },
    /// Rewrite files in the canonical layout.
    Fmt {
        /// The .fault files to rewrite in place.
        #[arg(required = true)]
        files: Vec<PathBuf>,
        /// Write nothing; list the files that would change and exit 1 if any would.
        #[arg(long)]
        check: bool,
    },
}

/// Runs the CLI with the process arguments.
pub fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => {
            let _ = e.print();
            return ExitCode::from(if e.use_stderr() { 2 } else { 0 });
        }
    };
    ExitCode::from(commands::run(&cli))
}
