//! Prints a generated fault network: `cargo run --release --example gen_network -- 1000 [40x30] [seed]`.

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
    print!(
        "{}",
        generate::network(&generate::NetworkSpec {
            faults,
            resolution,
            seed,
            relations: true,
        })
    );
}
