//! Fixed-size arrays that refuse a wrong number of entries: serde's own arrays
//! drop the extra ones without a word when read from TOML.

use serde::de::Error;
use serde::{Deserialize, Deserializer};

/// `[T; N]`, from a list of exactly `N` entries.
pub fn array<'de, D, T, const N: usize>(d: D) -> Result<[T; N], D::Error>
where
    D: Deserializer<'de>,
    T: Deserialize<'de>,
{
    let v: Vec<T> = Vec::deserialize(d)?;
    let got = v.len();
    v.try_into()
        .map_err(|_| D::Error::invalid_length(got, &format!("exactly {N} entries").as_str()))
}

/// As [`array()`], for a field that may be absent (use with `#[serde(default)]`).
pub fn option<'de, D, T, const N: usize>(d: D) -> Result<Option<[T; N]>, D::Error>
where
    D: Deserializer<'de>,
    T: Deserialize<'de>,
{
    array(d).map(Some)
}

/// A row of a [`matrix`].
struct Row<const C: usize>([f64; C]);

impl<'de, const C: usize> Deserialize<'de> for Row<C> {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        array(d).map(Row)
    }
}

/// `[[f64; C]; R]`, from exactly `R` lists of exactly `C` numbers.
pub fn matrix<'de, D, const R: usize, const C: usize>(d: D) -> Result<[[f64; C]; R], D::Error>
where
    D: Deserializer<'de>,
{
    let rows: [Row<C>; R] = array(d)?;
    Ok(rows.map(|r| r.0))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Debug, Deserialize)]
    struct Doc {
        #[serde(deserialize_with = "matrix")]
        m: [[f64; 2]; 2],
        #[serde(default, deserialize_with = "option")]
        o: Option<[f64; 2]>,
    }

    fn parse(text: &str) -> Result<Doc, String> {
        toml::from_str(text).map_err(|e| e.message().to_string())
    }

    #[test]
    fn lengths_are_exact() {
        let d = parse("m = [[1, 2], [3, 4]]\no = [5, 6]").expect("exact");
        assert_eq!((d.m, d.o), ([[1.0, 2.0], [3.0, 4.0]], Some([5.0, 6.0])));
        assert_eq!(parse("m = [[1, 2], [3, 4]]").expect("absent").o, None);
        let e = parse("m = [[1, 2, 9], [3, 4]]").expect_err("a row too long");
        assert!(
            e.contains("invalid length 3, expected exactly 2 entries"),
            "{e}"
        );
        let e = parse("m = [[1, 2]]").expect_err("a row missing");
        assert!(
            e.contains("invalid length 1, expected exactly 2 entries"),
            "{e}"
        );
        let e = parse("m = [[1, 2], [3, 4]]\no = [0.0, 1.0, 2.0]").expect_err("too long");
        assert!(e.contains("invalid length 3"), "{e}");
    }
}
