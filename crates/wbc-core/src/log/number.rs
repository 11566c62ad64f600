//! Numbers in the log's JSON: the text of `format!("{v:?}")`, written faster.
//!
//! Debug prints the shortest representation that reads back exactly (the
//! closest of them, ties to even), with an exponent below 1e-4 and from 1e16
//! on. serde_json's formatter finds the same digits several times faster, but
//! for three things: it breaks ties (a value whose exact decimal expansion is
//! one digit longer than its shortest form) another way, it writes plain
//! decimals in [1e-5, 1e-4), and it writes a positive exponent's sign. Values
//! that could tie, those in [1e-5, 1e-4) and those from 1e14 on are left to
//! Debug, and the sign is dropped, so that a log's bytes do not depend on
//! which of the two wrote them.

use std::fmt::Write as _;

use serde_json::ser::{CompactFormatter, Formatter};

/// Appends `v` as `{v:?}` writes it; `null` when it is not finite.
pub(crate) fn push_num(s: &mut String, v: f64) {
    if !v.is_finite() {
        s.push_str("null");
        return;
    }
    let a = v.abs();
    if a >= 1e14 || (1e-5..1e-4).contains(&a) || !tie_free(v) {
        let _ = write!(s, "{v:?}");
        return;
    }
    let mut bytes = [0u8; 32];
    let mut out: &mut [u8] = &mut bytes;
    if CompactFormatter.write_f64(&mut out, v).is_err() {
        let _ = write!(s, "{v:?}");
        return;
    }
    let n = 32 - out.len();
    let Ok(text) = std::str::from_utf8(&bytes[..n]) else {
        let _ = write!(s, "{v:?}");
        return;
    };
    // Debug writes a positive exponent without its sign.
    match text.as_bytes().iter().position(|&b| b == b'+') {
        Some(i) => {
            s.push_str(&text[..i]);
            s.push_str(&text[i + 1..]);
        }
        None => s.push_str(text),
    }
}

/// Whether no two shortest representations of `v` (finite, below 1e14) are
/// equally close: its exact decimal expansion has 19 significant digits or
/// more, or it is an integer (then its digits are exact, 14 at most).
fn tie_free(v: f64) -> bool {
    let bits = v.to_bits();
    let exponent = ((bits >> 52) & 0x7ff) as i32;
    let fraction = bits & ((1 << 52) - 1);
    let (m, e) = if exponent == 0 {
        (fraction, -1074)
    } else {
        (fraction | (1 << 52), exponent - 1075)
    };
    if m == 0 {
        return true;
    }
    let zeros = m.trailing_zeros();
    let (m, e) = (m >> zeros, e + zeros as i32);
    if e >= 0 {
        return true;
    }
    // v = m / 2^f = m 5^f / 10^f: its significant digits are those of m 5^f.
    let f = e.unsigned_abs();
    f >= 26 || u128::from(m) * 5u128.pow(f) >= 1_000_000_000_000_000_000
}

#[cfg(test)]
mod tests {
    use super::push_num;

    fn same(v: f64) {
        let mut s = String::new();
        push_num(&mut s, v);
        assert_eq!(s, format!("{v:?}"), "bits {:#x}", v.to_bits());
    }

    #[test]
    fn every_kind_of_value_is_written_as_debug_writes_it() {
        // Random bit patterns cover every exponent; the rest the log's own range.
        let mut x = 0x9e37_79b9_7f4a_7c15u64;
        for _ in 0..2_000_000 {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            let v = f64::from_bits(x);
            if v.is_finite() {
                same(v);
            }
            let scale = 10f64.powi((x % 40) as i32 - 20);
            same((x >> 11) as f64 / (1u64 << 53) as f64 * scale);
        }
        for e in -330..=310 {
            let p = 10f64.powi(e);
            for v in [
                p,
                -p,
                p.next_up(),
                p.next_down(),
                1.5 * p,
                9.999_999_999_999_999 * p,
            ] {
                if v.is_finite() {
                    same(v);
                }
            }
        }
        for v in [
            0.0,
            -0.0,
            1.0,
            -1.0,
            0.1,
            1e-4,
            1e-5,
            1e16,
            1e15,
            f64::MAX,
            f64::MIN_POSITIVE,
        ] {
            same(v);
        }
        for v in [
            5e-324,
            1e-300,
            123_456_789.0,
            0.000_123,
            0.000_012_3,
            2.5e-5,
        ] {
            same(v);
            same(-v);
        }
    }

    #[test]
    fn values_that_are_not_finite_are_null() {
        for v in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            let mut s = String::new();
            push_num(&mut s, v);
            assert_eq!(s, "null");
        }
    }
}
