//! How much memory a build may use: `--max-memory` and the memory the
//! system reports available, for the budget check of the check stage.

use crate::check::budget::{Limit, LimitSource};

/// Parses a `--max-memory` size: a positive number and a binary unit, `KB`,
/// `MB`, `GB` or `K`, `M`, `G` (any case; 1 KB = 1024 bytes, as
/// `/proc/meminfo` counts), e.g. `2GB`, `512M`, `1.5 GB`.
pub fn parse_size(text: &str) -> Result<u64, String> {
    let t = text.trim();
    let split = t
        .find(|c: char| !(c.is_ascii_digit() || c == '.'))
        .unwrap_or(t.len());
    let (number, unit) = (&t[..split], t[split..].trim());
    let scale: u64 = match unit.to_ascii_uppercase().as_str() {
        "K" | "KB" => 1 << 10,
        "M" | "MB" => 1 << 20,
        "G" | "GB" => 1 << 30,
        _ => {
            return Err(format!(
                "`{text}` needs a unit: KB, MB or GB (or K, M, G), e.g. 2GB"
            ))
        }
    };
    match number.parse::<f64>() {
        Ok(n) if n > 0.0 && n * (scale as f64) < u64::MAX as f64 => {
            Ok((n * scale as f64).round().max(1.0) as u64)
        }
        _ => Err(format!(
            "`{text}` is not a positive size such as 2GB or 512MB"
        )),
    }
}

/// The limit for a build: the smaller of `--max-memory` and the memory
/// available (`MemAvailable` of `/proc/meminfo`, where there is one).
pub fn limit(max_memory: Option<u64>) -> Option<Limit> {
    let available = std::fs::read_to_string("/proc/meminfo")
        .ok()
        .and_then(|m| mem_available(&m))
        .map(|bytes| Limit {
            bytes,
            source: LimitSource::Available,
        });
    let given = max_memory.map(|bytes| Limit {
        bytes,
        source: LimitSource::Given,
    });
    match (given, available) {
        (Some(g), Some(a)) if a.bytes < g.bytes => Some(a),
        (Some(g), _) => Some(g),
        (None, a) => a,
    }
}

/// `MemAvailable:  21894396 kB` in the text of `/proc/meminfo`, in bytes.
fn mem_available(meminfo: &str) -> Option<u64> {
    let line = meminfo.lines().find(|l| l.starts_with("MemAvailable:"))?;
    let mut words = line.split_whitespace().skip(1);
    let kb: u64 = words.next()?.parse().ok()?;
    (words.next() == Some("kB")).then(|| kb.saturating_mul(1024))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sizes_take_binary_units_in_either_spelling() {
        assert_eq!(parse_size("2GB"), Ok(2 << 30));
        assert_eq!(parse_size("2G"), Ok(2 << 30));
        assert_eq!(parse_size("512mb"), Ok(512 << 20));
        assert_eq!(parse_size("1.5 GB"), Ok(3 << 29));
        assert_eq!(parse_size("100K"), Ok(100 << 10));
        for bad in ["", "2", "GB", "2TB", "-1GB", "0MB", "2..5GB", "1e3MB"] {
            assert!(parse_size(bad).is_err(), "{bad:?}");
        }
    }

    #[test]
    fn mem_available_is_read_in_kilobytes() {
        let m = "MemTotal:       24683528 kB\nMemFree: 1 kB\nMemAvailable:   21894396 kB\n";
        assert_eq!(mem_available(m), Some(21894396 * 1024));
        assert_eq!(mem_available("MemTotal: 5 kB\n"), None);
    }
}
