//! The protobuf wire format, the part the dense channels use (protobuf's "Encoding" guide):
//! a field is its key, the varint `(number << 3) | wire_type`, then its value. A `double` is
//! wire type 1, its 8 bytes little-endian; a `string` is wire type 2, the varint of its
//! length, then its UTF-8 bytes. A varint holds 7 bits per byte, low groups first, the high
//! bit set on every byte but the last.

/// Wire type of a 64-bit value (`double`).
const I64: u32 = 1;
/// Wire type of a length-delimited value (`string`, `bytes`, an embedded message).
const LEN: u32 = 2;

/// Appends the varint of `v`.
pub fn varint(buf: &mut Vec<u8>, mut v: u64) {
    while v >= 0x80 {
        buf.push((v as u8) | 0x80);
        v >>= 7;
    }
    buf.push(v as u8);
}

/// Appends the key of field `number` with wire type `wire`.
fn key(buf: &mut Vec<u8>, number: u32, wire: u32) {
    varint(buf, u64::from((number << 3) | wire));
}

/// Appends field `number` as a `double` (always, also 0: a reader sees every field).
pub fn double(buf: &mut Vec<u8>, number: u32, v: f64) {
    key(buf, number, I64);
    buf.extend_from_slice(&v.to_le_bytes());
}

/// Appends field `number` as a `string`.
pub fn string(buf: &mut Vec<u8>, number: u32, s: &str) {
    key(buf, number, LEN);
    varint(buf, s.len() as u64);
    buf.extend_from_slice(s.as_bytes());
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The examples of protobuf's encoding guide: 150 is `96 01`; field 1 = 150 as a varint is
    /// `08 96 01`; field 2 = "testing" is `12 07 74 65 73 74 69 6e 67`.
    #[test]
    fn the_encoding_guides_examples() {
        let mut b = Vec::new();
        varint(&mut b, 150);
        assert_eq!(b, [0x96, 0x01]);
        b.clear();
        key(&mut b, 1, 0);
        varint(&mut b, 150);
        assert_eq!(b, [0x08, 0x96, 0x01]);
        b.clear();
        string(&mut b, 2, "testing");
        assert_eq!(b, [0x12, 0x07, 0x74, 0x65, 0x73, 0x74, 0x69, 0x6e, 0x67]);
        b.clear();
        // 1.0 as a double in field 1: key 09, then 3ff0000000000000 little-endian.
        double(&mut b, 1, 1.0);
        assert_eq!(b, [0x09, 0, 0, 0, 0, 0, 0, 0xf0, 0x3f]);
        b.clear();
        varint(&mut b, u64::MAX);
        assert_eq!(b.len(), 10);
        assert_eq!(b[9], 0x01);
    }
}
