//! Reading the messages of an MCAP file with every length bounded. The mcap crate's message
//! stream allocates whatever a record inside a chunk claims to hold, so one damaged length
//! field aborts the process (a 2.4e18-byte allocation); this reader runs the crate's sans-io
//! reader with a record length limit instead, so a damaged file ends in an error that says
//! where, after everything before it was read.

use mcap::records::Record;
use mcap::sans_io::linear_reader::{LinearReadEvent, LinearReader, LinearReaderOptions};
use std::collections::BTreeMap;
use std::io::Read;

/// No record of an rwsim recording comes near this size \[bytes\]; a larger claim is damage.
pub const RECORD_LIMIT_BYTES: usize = 64 << 20;

/// One message.
#[derive(Debug, Clone, PartialEq)]
pub struct Message {
    /// Channel topic.
    pub topic: String,
    /// Schema name ("" without a schema).
    pub schema: String,
    /// Log time \[ns\].
    pub log_time: u64,
    /// Payload.
    pub data: Vec<u8>,
}

/// A schema as recorded.
#[derive(Debug, Clone, PartialEq)]
pub struct SchemaRecord {
    /// Name.
    pub name: String,
    /// Encoding ("jsonschema", or "protobuf": a serialized FileDescriptorSet).
    pub encoding: String,
    /// The schema.
    pub data: Vec<u8>,
}

/// A channel as recorded.
#[derive(Debug, Clone, PartialEq)]
pub struct ChannelRecord {
    /// Topic.
    pub topic: String,
    /// Its schema's id.
    pub schema_id: u16,
    /// Message encoding ("json" or "protobuf").
    pub message_encoding: String,
}

/// Everything the message stream of a file holds: schemas and channels by id, and the
/// messages with their channel id.
#[derive(Debug, Clone, Default)]
pub struct Contents {
    /// Schemas by id.
    pub schemas: BTreeMap<u16, SchemaRecord>,
    /// Channels by id.
    pub channels: BTreeMap<u16, ChannelRecord>,
    /// (channel id, message) in file order.
    pub messages: Vec<(u16, Message)>,
    /// Metadata records by name.
    pub metadata: BTreeMap<String, BTreeMap<String, String>>,
    /// Attachments by name: (media type, data).
    pub attachments: BTreeMap<String, (String, Vec<u8>)>,
    /// The chunks, attachments and sections whose CRC failed (they were skipped).
    pub crc_failures: Vec<String>,
}

/// The messages of `bytes` in file order, for which `wanted(topic)` holds, with the schemas,
/// channels, metadata and attachments they came with, in one pass over the file, and the error
/// that stopped the reading early, if any (`ignore_end_magic` reads a truncated file). Chunks
/// and attachments whose CRC fails are skipped ([`checked`]); the returned
/// [`Contents::crc_failures`] says which.
///
/// An intact file is read once: the attachment, data-section and summary CRCs are checked
/// first (no decompression), and the reader checks each chunk's CRC as it decompresses it.
/// Only where something fails or the reading stops early is the file walked chunk by chunk,
/// the failing ones taken out and the rest read again.
pub fn contents(
    bytes: &[u8],
    ignore_end_magic: bool,
    wanted: impl Fn(&str) -> bool,
) -> (Contents, Option<String>) {
    if checked_with(bytes, false).failures.is_empty() {
        let (c, stopped) = contents_unchecked(bytes, ignore_end_magic, &wanted, true);
        if stopped.is_none() {
            return (c, stopped);
        }
    }
    let Checked {
        bytes: kept,
        failures,
    } = checked(bytes);
    let (mut c, stopped) = contents_unchecked(&kept, ignore_end_magic, &wanted, false);
    c.crc_failures = failures;
    (c, stopped)
}

/// A file with the records whose CRC fails taken out.
#[derive(Debug)]
pub struct Checked<'a> {
    /// The file without them (borrowed when nothing failed).
    pub bytes: std::borrow::Cow<'a, [u8]>,
    /// What failed, where: one line per chunk or attachment dropped, and the data or summary
    /// section whose CRC does not match.
    pub failures: Vec<String>,
}

const OP_FOOTER: u8 = 0x02;
const OP_CHUNK: u8 = 0x06;
const OP_ATTACHMENT: u8 = 0x09;
const OP_DATA_END: u8 = 0x0F;
const MAGIC_LEN: usize = 8;

/// Checks every CRC of an MCAP file, walking its top-level records: each chunk's (of its
/// records, decompressed), each attachment's, the data section's (in the data-end record)
/// and the summary section's (in the footer); a CRC of 0 means none was written. Chunks and
/// attachments that fail are taken out of the bytes returned, so that a reader skips them and
/// reads everything else. The walk stops where a record does not fit in the file (a
/// truncated file); the rest is left to the reader.
pub fn checked(bytes: &[u8]) -> Checked<'_> {
    checked_with(bytes, true)
}

/// [`checked`], the chunks' CRCs (which need their decompression) only with `chunks`.
fn checked_with(bytes: &[u8], chunks: bool) -> Checked<'_> {
    let mut failures = Vec::new();
    let mut dropped: Vec<std::ops::Range<usize>> = Vec::new();
    let mut pos = MAGIC_LEN.min(bytes.len());
    while bytes.len() - pos >= 9 {
        let op = bytes[pos];
        let len = u64::from_le_bytes(bytes[pos + 1..pos + 9].try_into().expect("8 bytes"));
        let Some(end) = (pos as u64 + 9)
            .checked_add(len)
            .filter(|e| *e <= bytes.len() as u64)
        else {
            break;
        };
        let end = end as usize;
        let body = &bytes[pos + 9..end];
        let failure = match op {
            OP_CHUNK if chunks => chunk_crc(body)
                .err()
                .map(|why| format!("chunk at byte {pos}: {why}")),
            OP_ATTACHMENT => attachment_crc(body)
                .err()
                .map(|why| format!("attachment at byte {pos}: {why}")),
            OP_DATA_END => {
                let saved = body
                    .get(..4)
                    .map_or(0, |b| u32::from_le_bytes(b.try_into().expect("4")));
                let actual = crc32fast::hash(&bytes[..pos]);
                (saved != 0 && saved != actual && failures.is_empty()).then(|| {
                    format!("the data section's CRC (at byte {pos}) does not match: a record outside the chunks is damaged")
                })
            }
            OP_FOOTER => summary_crc(bytes, pos, body).err(),
            _ => None,
        };
        if let Some(f) = failure {
            if matches!(op, OP_CHUNK | OP_ATTACHMENT) {
                dropped.push(pos..end);
            }
            failures.push(f);
        }
        if op == OP_FOOTER {
            break;
        }
        pos = end;
    }
    let bytes = if dropped.is_empty() {
        std::borrow::Cow::Borrowed(bytes)
    } else {
        let mut kept = Vec::with_capacity(bytes.len());
        let mut from = 0;
        for r in &dropped {
            kept.extend_from_slice(&bytes[from..r.start]);
            from = r.end;
        }
        kept.extend_from_slice(&bytes[from..]);
        std::borrow::Cow::Owned(kept)
    };
    Checked { bytes, failures }
}

/// A little-endian reader over a record body.
struct Fields<'a>(&'a [u8], usize);

impl<'a> Fields<'a> {
    fn take(&mut self, n: usize) -> Result<&'a [u8], String> {
        let end = self.1.checked_add(n).filter(|e| *e <= self.0.len());
        let end = end.ok_or_else(|| "a field longer than its record".to_string())?;
        let s = &self.0[self.1..end];
        self.1 = end;
        Ok(s)
    }
    fn u32(&mut self) -> Result<u32, String> {
        Ok(u32::from_le_bytes(self.take(4)?.try_into().expect("4")))
    }
    fn u64(&mut self) -> Result<u64, String> {
        Ok(u64::from_le_bytes(self.take(8)?.try_into().expect("8")))
    }
    fn bytes32(&mut self) -> Result<&'a [u8], String> {
        let n = self.u32()? as usize;
        self.take(n)
    }
    fn bytes64(&mut self) -> Result<&'a [u8], String> {
        let n = usize::try_from(self.u64()?).map_err(|_| "a length beyond memory".to_string())?;
        self.take(n)
    }
}

/// A chunk's CRC: the CRC-32 of its records, uncompressed, against the one it stores.
fn chunk_crc(body: &[u8]) -> Result<(), String> {
    let mut f = Fields(body, 0);
    let _times = f.take(16)?;
    let size = f.u64()?;
    let saved = f.u32()?;
    let compression = f.bytes32()?.to_vec();
    let records = f.bytes64()?;
    if saved == 0 {
        return Ok(());
    }
    if size > RECORD_LIMIT_BYTES as u64 * 16 {
        return Err(format!("it claims {size} bytes uncompressed"));
    }
    let data: std::borrow::Cow<[u8]> = match compression.as_slice() {
        b"" => std::borrow::Cow::Borrowed(records),
        b"zstd" => std::borrow::Cow::Owned(
            zstd::bulk::decompress(records, size as usize)
                .map_err(|e| format!("its zstd data does not decompress: {e}"))?,
        ),
        b"lz4" => {
            let mut out = Vec::with_capacity(size as usize);
            let mut d = lz4::Decoder::new(records)
                .map_err(|e| format!("its lz4 data does not decompress: {e}"))?;
            std::io::copy(&mut (&mut d).take(size + 1), &mut out)
                .map_err(|e| format!("its lz4 data does not decompress: {e}"))?;
            std::borrow::Cow::Owned(out)
        }
        other => {
            return Err(format!(
                "unknown compression \"{}\"",
                String::from_utf8_lossy(other)
            ))
        }
    };
    if data.len() as u64 != size {
        return Err(format!(
            "it holds {} bytes uncompressed where it claims {size}",
            data.len()
        ));
    }
    let actual = crc32fast::hash(&data);
    if actual != saved {
        return Err(format!(
            "CRC {actual:08x} where it stores {saved:08x}; its messages are skipped"
        ));
    }
    Ok(())
}

/// An attachment's CRC: the CRC-32 of the record's fields before it.
fn attachment_crc(body: &[u8]) -> Result<(), String> {
    let mut f = Fields(body, 0);
    f.take(16)?;
    f.bytes32()?;
    f.bytes32()?;
    f.bytes64()?;
    let covered = f.1;
    let saved = f.u32()?;
    let actual = crc32fast::hash(&body[..covered]);
    if saved != 0 && saved != actual {
        return Err(format!(
            "CRC {actual:08x} where it stores {saved:08x}; it is skipped"
        ));
    }
    Ok(())
}

/// The summary section's CRC, stored in the footer at `pos`: the CRC-32 of the summary
/// section and the footer's fields before it.
fn summary_crc(bytes: &[u8], pos: usize, body: &[u8]) -> Result<(), String> {
    let mut f = Fields(body, 0);
    let start = f.u64()?;
    f.u64()?;
    let saved = f.u32()?;
    if saved == 0 || start == 0 {
        return Ok(());
    }
    let covered_end = pos + 9 + 16;
    let start = usize::try_from(start).unwrap_or(usize::MAX);
    if start > pos {
        return Err(format!(
            "the footer puts the summary section at byte {start}, after the footer at byte {pos}"
        ));
    }
    let actual = crc32fast::hash(&bytes[start..covered_end]);
    if actual != saved {
        return Err(format!(
            "the summary section's CRC does not match ({actual:08x} where the footer stores {saved:08x}): its index is damaged"
        ));
    }
    Ok(())
}

/// [`contents`] without the checks of [`checked`]; with `chunk_crcs`, the reader checks each
/// chunk's CRC before it yields the chunk's records (and stops with an error if one fails).
fn contents_unchecked(
    bytes: &[u8],
    ignore_end_magic: bool,
    wanted: impl Fn(&str) -> bool,
    chunk_crcs: bool,
) -> (Contents, Option<String>) {
    let limit = RECORD_LIMIT_BYTES.max(bytes.len());
    let mut reader = LinearReader::new_with_options(
        LinearReaderOptions::default()
            .with_record_length_limit(limit)
            .with_skip_end_magic(ignore_end_magic)
            .with_prevalidate_chunk_crcs(chunk_crcs),
    );
    let mut out = Contents::default();
    let mut pos = 0usize;
    while let Some(event) = reader.next_event() {
        let (opcode, data) = match event {
            Err(e) => return (out, Some(e.to_string())),
            Ok(LinearReadEvent::ReadRequest(need)) => {
                let n = need.min(bytes.len() - pos);
                reader.insert(n).copy_from_slice(&bytes[pos..pos + n]);
                reader.notify_read(n);
                pos += n;
                continue;
            }
            Ok(LinearReadEvent::Record { opcode, data }) => (opcode, data),
        };
        match mcap::parse_record(opcode, data) {
            Ok(Record::Schema { header, data }) => {
                out.schemas.insert(
                    header.id,
                    SchemaRecord {
                        name: header.name,
                        encoding: header.encoding,
                        data: data.into_owned(),
                    },
                );
            }
            Ok(Record::Channel(c)) => {
                out.channels.insert(
                    c.id,
                    ChannelRecord {
                        topic: c.topic,
                        schema_id: c.schema_id,
                        message_encoding: c.message_encoding,
                    },
                );
            }
            Ok(Record::Message { header, data }) => {
                let Some(ch) = out.channels.get(&header.channel_id) else {
                    let id = header.channel_id;
                    return (out, Some(format!("a message on unknown channel {id}")));
                };
                if wanted(&ch.topic) {
                    let m = Message {
                        topic: ch.topic.clone(),
                        schema: out
                            .schemas
                            .get(&ch.schema_id)
                            .map_or(String::new(), |s| s.name.clone()),
                        log_time: header.log_time,
                        data: data.into_owned(),
                    };
                    out.messages.push((header.channel_id, m));
                }
            }
            Ok(Record::Metadata(m)) => {
                out.metadata.insert(m.name, m.metadata);
            }
            Ok(Record::Attachment { header, data, .. }) => {
                out.attachments
                    .insert(header.name, (header.media_type, data.into_owned()));
            }
            Ok(_) => {}
            Err(e) => return (out, Some(e.to_string())),
        }
    }
    (out, None)
}
