//! The checks of the walker: a chunk's lengths, its decompression and CRC, an attachment's
//! fields and CRC.

use std::io::Read;

/// The largest uncompressed size a chunk of `compressed` bytes may claim \[bytes\]: zstd or
/// lz4 do not expand 1 byte into more than about 1000 here, and no chunk exceeds 1 GiB; a
/// larger claim is a damaged length field (which a reader would try to allocate).
pub fn max_uncompressed_bytes(compressed: u64) -> u64 {
    compressed
        .saturating_mul(1024)
        .saturating_add(1 << 20)
        .min(1 << 30)
}

/// Why a chunk's header cannot be right, if it cannot: an uncompressed chunk's two sizes must
/// agree, and the uncompressed size must be plausible ([`max_uncompressed_bytes`]).
pub(super) fn implausible_chunk(h: &mcap::records::ChunkHeader, compressed: u64) -> Option<String> {
    let size = h.uncompressed_size;
    if h.compression.is_empty() && size != compressed {
        return Some(format!(
            "an uncompressed chunk claims {size} bytes for {compressed}"
        ));
    }
    (size > max_uncompressed_bytes(compressed))
        .then(|| format!("a chunk claims {size} bytes uncompressed from {compressed}"))
}

/// Why a chunk or an attachment is skipped, in words ("CRC 1a2b3c4d where it stores ...").
#[derive(Debug, Clone, PartialEq)]
pub(super) struct Damage(String);

impl std::fmt::Display for Damage {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl From<String> for Damage {
    fn from(s: String) -> Self {
        Self(s)
    }
}

/// A chunk's records, uncompressed, checked against its size and CRC.
pub(super) fn uncompressed(
    h: &mcap::records::ChunkHeader,
    records: &[u8],
) -> Result<Vec<u8>, Damage> {
    let size = h.uncompressed_size;
    let data = match h.compression.as_str() {
        "" => records.to_vec(),
        "zstd" => zstd::bulk::decompress(records, size as usize)
            .map_err(|e| format!("its zstd data does not decompress: {e}"))?,
        "lz4" => {
            let mut out = Vec::with_capacity(size as usize);
            let mut d = lz4::Decoder::new(records)
                .map_err(|e| format!("its lz4 data does not decompress: {e}"))?;
            std::io::copy(&mut (&mut d).take(size + 1), &mut out)
                .map_err(|e| format!("its lz4 data does not decompress: {e}"))?;
            out
        }
        other => return Err(Damage(format!("unknown compression \"{other}\""))),
    };
    if data.len() as u64 != size {
        return Err(Damage(format!(
            "it holds {} bytes uncompressed where it claims {size}",
            data.len()
        )));
    }
    let saved = h.uncompressed_crc;
    let actual = crc32fast::hash(&data);
    if saved != 0 && actual != saved {
        return Err(Damage(format!(
            "CRC {actual:08x} where it stores {saved:08x}; its messages are skipped"
        )));
    }
    Ok(data)
}

/// An attachment's CRC: the CRC-32 of the record's fields before it; also that its fields fit
/// the record (which [`mcap::parse_record`] assumes of the CRC's 4 bytes).
pub(super) fn attachment_crc(body: &[u8]) -> Result<(), Damage> {
    let mut f = Fields(body, 0);
    f.take(16)?;
    f.bytes(4)?;
    f.bytes(4)?;
    f.bytes(8)?;
    let covered = f.1;
    let saved = f.uint(4)? as u32;
    let actual = crc32fast::hash(&body[..covered]);
    if saved != 0 && saved != actual {
        return Err(Damage(format!(
            "CRC {actual:08x} where it stores {saved:08x}; it is skipped"
        )));
    }
    Ok(())
}

/// A little-endian reader over a record body, at an offset.
struct Fields<'a>(&'a [u8], usize);

impl<'a> Fields<'a> {
    fn take(&mut self, n: u64) -> Result<&'a [u8], String> {
        let end = (self.1 as u64)
            .checked_add(n)
            .filter(|e| *e <= self.0.len() as u64)
            .ok_or_else(|| "a field longer than its record".to_string())?;
        let s = &self.0[self.1..end as usize];
        self.1 = end as usize;
        Ok(s)
    }
    /// An unsigned integer of `n` (4 or 8) bytes.
    fn uint(&mut self, n: u64) -> Result<u64, String> {
        let mut v = [0u8; 8];
        v[..n as usize].copy_from_slice(self.take(n)?);
        Ok(u64::from_le_bytes(v))
    }
    /// A field of bytes after its length of `n` bytes.
    fn bytes(&mut self, n: u64) -> Result<&'a [u8], String> {
        let len = self.uint(n)?;
        self.take(len)
    }
}
