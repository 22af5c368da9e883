//! The `faultline` command: a thin layer over the library.

fn main() -> std::process::ExitCode {
    faultline::cli::main()
}
