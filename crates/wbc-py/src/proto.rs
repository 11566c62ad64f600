//! A protobuf (proto3) encoder for the few Foxglove messages the log writes.
//!
//! Fields are written in field-number order and default values (0, 0.0,
//! -0.0, false, "") are left out, as the Foxglove SDK (prost) writes them,
//! so that the bytes are the SDK's own; a sub-message is always written.

/// Appends `v` as a base-128 varint.
pub(crate) fn varint(buf: &mut Vec<u8>, mut v: u64) {
    while v >= 0x80 {
        buf.push((v as u8) | 0x80);
        v >>= 7;
    }
    buf.push(v as u8);
}

fn key(buf: &mut Vec<u8>, field: u32, wire: u8) {
    varint(buf, (u64::from(field) << 3) | u64::from(wire));
}

/// A `double` field.
pub(crate) fn double(buf: &mut Vec<u8>, field: u32, v: f64) {
    if v != 0.0 {
        key(buf, field, 1);
        buf.extend_from_slice(&v.to_le_bytes());
    }
}

/// A `uint32`, `uint64` or enum field.
pub(crate) fn uint(buf: &mut Vec<u8>, field: u32, v: u64) {
    if v != 0 {
        key(buf, field, 0);
        varint(buf, v);
    }
}

/// A `bool` field.
pub(crate) fn boolean(buf: &mut Vec<u8>, field: u32, v: bool) {
    if v {
        key(buf, field, 0);
        buf.push(1);
    }
}

/// A `string` field.
pub(crate) fn string(buf: &mut Vec<u8>, field: u32, s: &str) {
    if !s.is_empty() {
        bytes_field(buf, field, s.as_bytes());
    }
}

fn bytes_field(buf: &mut Vec<u8>, field: u32, data: &[u8]) {
    key(buf, field, 2);
    varint(buf, data.len() as u64);
    buf.extend_from_slice(data);
}

/// A sub-message field whose body `body` writes.
pub(crate) fn message(buf: &mut Vec<u8>, field: u32, body: impl FnOnce(&mut Vec<u8>)) {
    let mut inner = Vec::new();
    body(&mut inner);
    bytes_field(buf, field, &inner);
}

/// `x`, `y`, `z` (and `w`) doubles: a `Vector3`, `Point3` or `Quaternion`.
pub(crate) fn doubles(buf: &mut Vec<u8>, values: &[f64]) {
    for (i, &v) in values.iter().enumerate() {
        double(buf, i as u32 + 1, v);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_left_out_and_varints_are_little_endian_groups() {
        let mut b = Vec::new();
        uint(&mut b, 1, 5);
        uint(&mut b, 2, 0);
        double(&mut b, 3, -0.0);
        boolean(&mut b, 4, false);
        string(&mut b, 5, "");
        assert_eq!(b, [0x08, 0x05]);
        let mut v = Vec::new();
        varint(&mut v, 300);
        assert_eq!(v, [0xac, 0x02]);
        let mut m = Vec::new();
        message(&mut m, 4, |b| doubles(b, &[0.0, 0.0, 1.0]));
        assert_eq!(m[..3], [0x22, 0x09, 0x19]);
        let mut e = Vec::new();
        message(&mut e, 4, |_| {});
        assert_eq!(e, [0x22, 0x00]);
    }
}
