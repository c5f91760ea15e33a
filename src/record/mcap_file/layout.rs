//! The byte layouts of the records [`super::McapFile`] writes (MCAP spec, "Records"): the
//! opcodes, the message record's fixed prefix, and the bodies, serialized by binrw from the
//! mcap crate's own record types or, for the two written per chunk, by hand in the same layout
//! (a test holds the message index to the crate's serialization).

use mcap::records::{MessageIndexEntry, SchemaHeader};
use std::io::Cursor;

/// MCAP opcodes (spec, "Records").
pub(super) mod op {
    pub const HEADER: u8 = 0x01;
    pub const FOOTER: u8 = 0x02;
    pub const SCHEMA: u8 = 0x03;
    pub const CHANNEL: u8 = 0x04;
    pub const MESSAGE: u8 = 0x05;
    pub const CHUNK: u8 = 0x06;
    pub const MESSAGE_INDEX: u8 = 0x07;
    pub const CHUNK_INDEX: u8 = 0x08;
    pub const ATTACHMENT: u8 = 0x09;
    pub const ATTACHMENT_INDEX: u8 = 0x0A;
    pub const STATISTICS: u8 = 0x0B;
    pub const METADATA: u8 = 0x0C;
    pub const METADATA_INDEX: u8 = 0x0D;
    pub const SUMMARY_OFFSET: u8 = 0x0E;
    pub const DATA_END: u8 = 0x0F;
}

/// Bytes of a message record before its data: opcode 1, length 8, channel id 2, sequence 4,
/// log time 8, publish time 8.
pub(super) const MESSAGE_PREFIX: usize = 1 + 8 + 2 + 4 + 8 + 8;

/// Serializes a binrw record body.
pub(super) fn body<T>(value: &T) -> Vec<u8>
where
    T: for<'a> binrw::BinWrite<Args<'a> = ()>,
{
    let mut c = Cursor::new(Vec::new());
    binrw::BinWriterExt::write_le(&mut c, value).expect("a record serializes into memory");
    c.into_inner()
}

/// Each record's body serialized.
pub(super) fn bodies<T>(records: &[T]) -> Vec<Vec<u8>>
where
    T: for<'a> binrw::BinWrite<Args<'a> = ()>,
{
    records.iter().map(body).collect()
}

/// A MessageIndex record's body into `out` (emptied first): the channel id (u16), then the
/// entries as an array, its byte length (u32) then each (log time u64, offset u64), as
/// [`mcap::records::MessageIndex`] serializes it.
pub(super) fn message_index_body(
    channel_id: u16,
    records: &[MessageIndexEntry],
    out: &mut Vec<u8>,
) {
    out.clear();
    out.extend_from_slice(&channel_id.to_le_bytes());
    out.extend_from_slice(&((16 * records.len()) as u32).to_le_bytes());
    for r in records {
        out.extend_from_slice(&r.log_time.to_le_bytes());
        out.extend_from_slice(&r.offset.to_le_bytes());
    }
}

/// A Schema record's body: its header, then its data with a u32 length.
pub(super) fn schema_body(header: &SchemaHeader, data: &[u8]) -> Vec<u8> {
    let mut b = body(header);
    b.extend_from_slice(&(data.len() as u32).to_le_bytes());
    b.extend_from_slice(data);
    b
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The hand-written MessageIndex body is the one the mcap crate's type serializes.
    #[test]
    fn a_message_index_body_is_the_crates_serialization() {
        let records: Vec<MessageIndexEntry> = (0..5u64)
            .map(|k| MessageIndexEntry {
                log_time: 1_000_000_007 * k + 3,
                offset: 31 * k + (k << 40),
            })
            .collect();
        let mut out = vec![0xAB; 7];
        message_index_body(513, &records, &mut out);
        let want = body(&mcap::records::MessageIndex {
            channel_id: 513,
            records,
        });
        assert_eq!(out, want);
    }
}
