//! Prints a generated fault network:
//! `cargo run --release --example gen_network -- 1000 [40x30] [seed] [--no-relations] [--dense] [--profiles]`
//! (`--no-relations`: independent faults, bodies only, as in the build bench;
//! `--dense`: faults four times as close, each crossing a dozen others, and
//! about 2.5 relations per fault (2,415 at 1,000 faults, seed 1);
//! `--profiles`: two plans and a vertical section that the faults cross).

#[path = "../benches/support/generate.rs"]
mod generate;

fn main() {
    let mut positional = Vec::new();
    let (mut relations, mut profiles, mut dense) = (true, false, false);
    for arg in std::env::args().skip(1) {
        match arg.as_str() {
            "--no-relations" => relations = false,
            "--profiles" => profiles = true,
            "--dense" => dense = true,
            other if other.starts_with("--") => {
                eprintln!(
                    "gen_network: unknown argument `{other}` (expected --no-relations, --dense or --profiles)"
                );
                std::process::exit(2);
            }
            _ => positional.push(arg),
        }
    }
    if positional.len() > 3 {
        eprintln!(
            "gen_network: unexpected argument `{}` (expected FAULTS [UxV] [SEED])",
            positional[3]
        );
        std::process::exit(2);
    }
    let mut positional = positional.into_iter();
    let faults = positional
        .next()
        .and_then(|a| a.parse().ok())
        .unwrap_or(100);
    let resolution = positional
        .next()
        .and_then(|a| {
            let (u, v) = a.split_once('x')?;
            Some((u.parse().ok()?, v.parse().ok()?))
        })
        .unwrap_or((40, 30));
    let seed = positional.next().and_then(|a| a.parse().ok()).unwrap_or(1);
    let spec = generate::NetworkSpec {
        faults,
        resolution,
        seed,
        relations,
    };
    if dense {
        print!("{}", generate::dense_network(&spec));
    } else {
        print!("{}", generate::network(&spec));
    }
    if profiles && dense {
        print!("{}", generate::dense_profiles(&spec));
    } else if profiles {
        print!("{}", generate::profiles(&spec));
    }
}
