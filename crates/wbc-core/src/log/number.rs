//! Numbers in the log's JSON: the shortest text that reads back to the same
//! double (serde_json's formatter, Ryu), `null` for what JSON cannot hold.

use serde_json::ser::{CompactFormatter, Formatter};

/// Appends `v`, or `null` when it is not finite.
pub(crate) fn push_num(s: &mut String, v: f64) {
    if !v.is_finite() {
        s.push_str("null");
        return;
    }
    // A finite double's text is at most 24 bytes; the buffer cannot run short.
    let mut bytes = [0u8; 32];
    let mut out: &mut [u8] = &mut bytes;
    if CompactFormatter.write_f64(&mut out, v).is_ok() {
        let n = 32 - out.len();
        if let Ok(text) = std::str::from_utf8(&bytes[..n]) {
            s.push_str(text);
            return;
        }
    }
    s.push_str("null");
}

#[cfg(test)]
mod tests {
    use super::push_num;

    fn text(v: f64) -> String {
        let mut s = String::new();
        push_num(&mut s, v);
        s
    }

    #[test]
    fn every_finite_value_reads_back_to_the_same_bits() {
        // Random bit patterns cover every exponent; the rest the log's own range.
        let mut x = 0x9e37_79b9_7f4a_7c15u64;
        for _ in 0..200_000 {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            let scale = 10f64.powi((x % 40) as i32 - 20);
            for v in [
                f64::from_bits(x),
                (x >> 11) as f64 / (1u64 << 53) as f64 * scale,
            ] {
                if v.is_finite() {
                    let s = text(v);
                    let back: f64 = s.parse().unwrap_or(f64::NAN);
                    assert_eq!(back.to_bits(), v.to_bits(), "{s}");
                    assert!(serde_json::from_str::<f64>(&s).is_ok(), "{s}");
                }
            }
        }
        for (v, s) in [(0.0, "0.0"), (-0.0, "-0.0"), (1.0, "1.0"), (0.1, "0.1")] {
            assert_eq!(text(v), s);
        }
        assert_eq!(text(f64::MAX).parse::<f64>().ok(), Some(f64::MAX));
    }

    #[test]
    fn values_that_are_not_finite_are_null() {
        for v in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            assert_eq!(text(v), "null");
        }
    }
}
