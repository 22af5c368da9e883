//! Prints a generated fault network:
//! `cargo run --release --example gen_network -- 1000 [40x30] [seed] [--no-relations]`
//! (`--no-relations`: independent faults, bodies only, as in the build bench).

#[path = "../benches/support/generate.rs"]
mod generate;

fn main() {
    let mut args = std::env::args().skip(1);
    let faults = args.next().and_then(|a| a.parse().ok()).unwrap_or(100);
    let resolution = args
        .next()
        .and_then(|a| {
            let (u, v) = a.split_once('x')?;
            Some((u.parse().ok()?, v.parse().ok()?))
        })
        .unwrap_or((40, 30));
    let seed = args.next().and_then(|a| a.parse().ok()).unwrap_or(1);
    let relations = match args.next().as_deref() {
        None => true,
        Some("--no-relations") => false,
        Some(other) => {
            eprintln!("gen_network: unknown argument `{other}` (expected --no-relations)");
            std::process::exit(2);
        }
    };
    print!(
        "{}",
        generate::network(&generate::NetworkSpec {
            faults,
            resolution,
            seed,
            relations,
        })
    );
}
