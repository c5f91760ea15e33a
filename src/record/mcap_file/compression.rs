//! How a chunk's records are stored (MCAP's `compression` field of a chunk,
//! `recording.compression`): compressed by zstd in one call per chunk, or stored as they are.
//! The bytes and the writer's CPU of each are measured in docs/PERFORMANCE.md, "a sixth stop".

use std::io;

/// How the chunks' records are stored.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub enum Compression {
    /// zstd at its fastest level, with [`zstd_compressor`]'s parameters: the x10 run's chunks
    /// in 2.8 times fewer bytes, for about half of the writer thread's CPU.
    #[default]
    Zstd,
    /// Stored as they are (MCAP's empty compression): no compression CPU, 2.2 times the file.
    None,
}

impl Compression {
    /// The chunk's `compression` field, as MCAP names it ("zstd", or "" for none).
    pub fn mcap_name(self) -> &'static str {
        match self {
            Self::Zstd => "zstd",
            Self::None => "",
        }
    }
}

/// zstd's level for the chunks: its fastest standard level (docs/PERFORMANCE.md measures
/// level 3 and the negative ones against it).
const ZSTD_LEVEL: i32 = 1;

/// The chunks' zstd compressor at [`ZSTD_LEVEL`], with two of zstd's parameters set for what a
/// chunk holds (message records of little-endian doubles, whose mantissas are close to random
/// bytes): literals stored raw, not Huffman-coded (`ZSTD_c_literalCompressionMode`), and
/// matches from 5 bytes (`ZSTD_c_minMatch`; level 1 takes 6 at this size). On the 144 chunks
/// of the x10 run, compressed 60 times each, alternated (docs/PERFORMANCE.md): 16.2 ms and
/// 3.74 MB at level 1, 14.2 ms and 3.48 MB so. Any zstd decoder reads the frames.
fn zstd_compressor() -> io::Result<zstd::bulk::Compressor<'static>> {
    use zstd::zstd_safe::{CParameter, ParamSwitch};
    let mut z = zstd::bulk::Compressor::new(ZSTD_LEVEL)?;
    z.set_parameter(CParameter::LiteralCompressionMode(ParamSwitch::Disable))?;
    z.set_parameter(CParameter::MinMatch(5))?;
    Ok(z)
}

/// The compressor of one file's chunks.
pub(super) enum Compressor {
    Zstd(zstd::bulk::Compressor<'static>),
    None,
}

impl Compressor {
    pub(super) fn new(compression: Compression) -> io::Result<Self> {
        Ok(match compression {
            Compression::Zstd => Self::Zstd(zstd_compressor()?),
            Compression::None => Self::None,
        })
    }

    /// What it stores.
    pub(super) fn kind(&self) -> Compression {
        match self {
            Self::Zstd(_) => Compression::Zstd,
            Self::None => Compression::None,
        }
    }

    /// The bytes to store for `records`: compressed into `buf` (emptied first), or `records`
    /// themselves, uncompressed (no copy).
    pub(super) fn store<'a>(
        &mut self,
        records: &'a [u8],
        buf: &'a mut Vec<u8>,
    ) -> io::Result<&'a [u8]> {
        match self {
            Self::Zstd(z) => {
                buf.clear();
                buf.reserve(zstd::zstd_safe::compress_bound(records.len()));
                z.compress_to_buffer(records, buf)?;
                Ok(buf)
            }
            Self::None => Ok(records),
        }
    }
}
