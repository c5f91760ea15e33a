//! The MCAP file of a recording, written record by record (MCAP spec, mcap.dev/spec): the
//! magic, a Header, then the data section (schemas, channels, attachments, metadata and the
//! messages in chunks, each followed by its message indexes), DataEnd with the data
//! section's CRC-32, the summary (schemas, channels, statistics, chunk, attachment and
//! metadata indexes, summary offsets), the Footer with the summary's CRC-32, and the magic.
//!
//! A chunk is assembled in memory: each message record (opcode 0x05, length, channel id,
//! sequence, log and publish time, data) is appended to one buffer, and when the buffer
//! reaches the chunk size it is compressed in one call (or stored as it is, [`compression`])
//! and written, with its true lengths, in one write, followed by its message indexes, and the
//! file is flushed. The mcap crate's
//! `Writer` hands every field of every record to a streaming compressor as a separate write
//! (`ChunkWriter::write_record` -> `write_record(&mut self.compressor, ..)`, each field a
//! `zio::Writer::write`, a `ZSTD_compressStream2` call) and patches the chunk's header by
//! seeking back; this is where the recording's writer spent most of its time
//! (docs/PERFORMANCE.md). The records' layouts are the crate's own types
//! ([`mcap::records`], serialized by binrw; [`layout`]), so readers see the same records either
//! way.

use mcap::records::{
    AttachmentHeader, AttachmentIndex, Channel, ChunkIndex, DataEnd, Header, MessageIndexEntry,
    Metadata, MetadataIndex, SchemaHeader, Statistics, SummaryOffset,
};
use std::collections::BTreeMap;
use std::io::{self, Write};

mod compression;
mod layout;
pub use compression::Compression;
use compression::Compressor;
use layout::{bodies, body, message_index_body, op, schema_body, MESSAGE_PREFIX};

/// The chunk being assembled (its buffers are kept from one chunk to the next).
#[derive(Default)]
struct OpenChunk {
    /// The message records, uncompressed.
    records: Vec<u8>,
    /// Earliest and latest log time \[ns\] (None: no message yet).
    bounds: Option<(u64, u64)>,
    /// Per channel (at its id - 1), each message's log time and offset in `records`.
    index: Vec<Vec<MessageIndexEntry>>,
}

/// An MCAP file being written to `W` (which keeps what it is given until it is flushed; the
/// recording's [`super::committed::Committed`]).
pub struct McapFile<W: Write> {
    w: W,
    /// Bytes written to `w` so far, the position of the next record \[bytes\].
    pos: u64,
    /// CRC-32 of everything written before DataEnd.
    data_crc: crc32fast::Hasher,
    /// Uncompressed bytes at which a chunk is closed.
    chunk_bytes: usize,
    chunk: OpenChunk,
    /// The compressed chunk, reused.
    compressed: Vec<u8>,
    /// How the chunks are stored.
    compressor: Compressor,
    /// The schemas with their data, in id order (id = position + 1).
    schemas: Vec<(SchemaHeader, Vec<u8>)>,
    /// The channels, in id order (id = position + 1).
    channels: Vec<Channel>,
    chunk_indexes: Vec<ChunkIndex>,
    attachment_indexes: Vec<AttachmentIndex>,
    metadata_indexes: Vec<MetadataIndex>,
    /// Messages per channel, at its id - 1.
    message_counts: Vec<u64>,
}

impl<W: Write> McapFile<W> {
    /// Starts the file: the magic and a Header (empty profile, this library's name); chunks
    /// of `chunk_bytes` stored with `compression` ([`Compressor`]).
    pub fn new(w: W, chunk_bytes: usize, compression: Compression) -> io::Result<Self> {
        let mut f = Self {
            w,
            pos: 0,
            data_crc: crc32fast::Hasher::new(),
            chunk_bytes,
            chunk: OpenChunk {
                records: Vec::with_capacity(chunk_bytes + 4096),
                ..OpenChunk::default()
            },
            compressed: Vec::new(),
            compressor: Compressor::new(compression)?,
            schemas: Vec::new(),
            channels: Vec::new(),
            chunk_indexes: Vec::new(),
            attachment_indexes: Vec::new(),
            metadata_indexes: Vec::new(),
            message_counts: Vec::new(),
        };
        f.raw(mcap::MAGIC)?;
        let header = Header {
            profile: String::new(),
            library: concat!("rwsim/", env!("CARGO_PKG_VERSION")).into(),
        };
        f.record(op::HEADER, &[&body(&header)])?;
        Ok(f)
    }

    /// The writer the file goes to.
    pub fn get_ref(&self) -> &W {
        &self.w
    }

    /// Writes bytes to the file, counted and in the data section's CRC.
    fn raw(&mut self, bytes: &[u8]) -> io::Result<()> {
        self.w.write_all(bytes)?;
        self.data_crc.update(bytes);
        self.pos += bytes.len() as u64;
        Ok(())
    }

    /// Writes a record: its opcode, the total length of `parts`, the parts.
    fn record(&mut self, opcode: u8, parts: &[&[u8]]) -> io::Result<()> {
        let len: usize = parts.iter().map(|p| p.len()).sum();
        let mut head = [0u8; 9];
        head[0] = opcode;
        head[1..].copy_from_slice(&(len as u64).to_le_bytes());
        self.raw(&head)?;
        for p in parts {
            self.raw(p)?;
        }
        Ok(())
    }

    /// Registers a schema (an identical one already registered keeps its id) and writes its
    /// record. Ids count from 1 (0 is "no schema").
    pub fn add_schema(&mut self, name: &str, encoding: &str, data: &[u8]) -> io::Result<u16> {
        if let Some((h, _)) = self
            .schemas
            .iter()
            .find(|(h, d)| h.name == name && h.encoding == encoding && d == data)
        {
            return Ok(h.id);
        }
        let id = self.schemas.len() as u16 + 1;
        let header = SchemaHeader {
            id,
            name: name.into(),
            encoding: encoding.into(),
        };
        self.record(op::SCHEMA, &[&schema_body(&header, data)])?;
        self.schemas.push((header, data.to_vec()));
        Ok(id)
    }

    /// Registers a channel (an identical one already registered keeps its id) and writes its
    /// record. Ids count from 1.
    pub fn add_channel(
        &mut self,
        schema_id: u16,
        topic: &str,
        message_encoding: &str,
        metadata: &BTreeMap<String, String>,
    ) -> io::Result<u16> {
        if let Some(c) = self.channels.iter().find(|c| {
            c.schema_id == schema_id
                && c.topic == topic
                && c.message_encoding == message_encoding
                && &c.metadata == metadata
        }) {
            return Ok(c.id);
        }
        let id = self.channels.len() as u16 + 1;
        let channel = Channel {
            id,
            schema_id,
            topic: topic.into(),
            message_encoding: message_encoding.into(),
            metadata: metadata.clone(),
        };
        self.record(op::CHANNEL, &[&body(&channel)])?;
        self.channels.push(channel);
        self.message_counts.push(0);
        self.chunk.index.push(Vec::new());
        Ok(id)
    }

    /// Writes an attachment (its CRC-32 over log time to data) and keeps its index.
    pub fn attach(
        &mut self,
        name: &str,
        media_type: &str,
        data: &[u8],
        log_time: u64,
        create_time: u64,
    ) -> io::Result<()> {
        self.close_chunk()?;
        let offset = self.pos;
        let h = body(&AttachmentHeader {
            log_time,
            create_time,
            name: name.into(),
            media_type: media_type.into(),
        });
        let len = (data.len() as u64).to_le_bytes();
        let mut crc = crc32fast::Hasher::new();
        crc.update(&h);
        crc.update(&len);
        crc.update(data);
        let crc = crc.finalize().to_le_bytes();
        self.record(op::ATTACHMENT, &[&h, &len, data, &crc])?;
        self.attachment_indexes.push(AttachmentIndex {
            offset,
            length: self.pos - offset,
            log_time,
            create_time,
            data_size: data.len() as u64,
            name: name.into(),
            media_type: media_type.into(),
        });
        Ok(())
    }

    /// Writes a metadata record and keeps its index.
    pub fn write_metadata(&mut self, metadata: &Metadata) -> io::Result<()> {
        self.close_chunk()?;
        let offset = self.pos;
        self.record(op::METADATA, &[&body(metadata)])?;
        self.metadata_indexes.push(MetadataIndex {
            offset,
            length: self.pos - offset,
            name: metadata.name.clone(),
        });
        Ok(())
    }

    /// Appends a message record to the open chunk, which is closed, compressed, written and
    /// flushed once it holds the chunk size. A channel id that was not registered is refused.
    pub fn write_message(
        &mut self,
        channel_id: u16,
        sequence: u32,
        log_time: u64,
        publish_time: u64,
        data: &[u8],
    ) -> io::Result<()> {
        self.write_message_with(channel_id, sequence, log_time, publish_time, |b| {
            b.extend_from_slice(data)
        })
    }

    /// [`Self::write_message`] with the data appended by `fill` straight into the chunk (no
    /// copy of the message between its encoder and the chunk); `fill` only appends.
    pub fn write_message_with(
        &mut self,
        channel_id: u16,
        sequence: u32,
        log_time: u64,
        publish_time: u64,
        fill: impl FnOnce(&mut Vec<u8>),
    ) -> io::Result<()> {
        let slot = usize::from(channel_id).wrapping_sub(1);
        if slot >= self.channels.len() {
            return Err(io::Error::new(
                io::ErrorKind::InvalidInput,
                format!("a message on channel {channel_id}, which was not added"),
            ));
        }
        let c = &mut self.chunk;
        let offset = c.records.len();
        let mut head = [0u8; MESSAGE_PREFIX];
        head[0] = op::MESSAGE;
        head[9..11].copy_from_slice(&channel_id.to_le_bytes());
        head[11..15].copy_from_slice(&sequence.to_le_bytes());
        head[15..23].copy_from_slice(&log_time.to_le_bytes());
        head[23..31].copy_from_slice(&publish_time.to_le_bytes());
        c.records.extend_from_slice(&head);
        fill(&mut c.records);
        // The record's length, known once its data is in: from the channel id to the end.
        let length = (c.records.len() - offset - 9) as u64;
        c.records[offset + 1..offset + 9].copy_from_slice(&length.to_le_bytes());
        c.index[slot].push(MessageIndexEntry {
            log_time,
            offset: offset as u64,
        });
        c.bounds = Some(match c.bounds {
            None => (log_time, log_time),
            Some((a, b)) => (a.min(log_time), b.max(log_time)),
        });
        self.message_counts[slot] += 1;
        if c.records.len() >= self.chunk_bytes {
            self.close_chunk()?;
            self.w.flush()?;
        }
        Ok(())
    }

    /// Compresses and writes the open chunk (if it holds a message) and its message indexes.
    fn close_chunk(&mut self) -> io::Result<()> {
        let Some((start, end)) = self.chunk.bounds else {
            return Ok(());
        };
        let mut chunk = std::mem::take(&mut self.chunk);
        let written = self.write_chunk(&chunk, (start, end));
        // The chunk's buffers are kept for the next one, emptied also after a failed write
        // (one index per channel stays in place: a later message never finds it missing).
        chunk.records.clear();
        chunk.bounds = None;
        chunk.index.iter_mut().for_each(Vec::clear);
        self.chunk = chunk;
        written
    }

    /// Compresses (or not) and writes `chunk`, its messages between the log times `start` and
    /// `end` \[ns\], and its message indexes; keeps its chunk index.
    fn write_chunk(&mut self, chunk: &OpenChunk, (start, end): (u64, u64)) -> io::Result<()> {
        let uncompressed_crc = crc32fast::hash(&chunk.records);
        let mut compressed = std::mem::take(&mut self.compressed);
        let stored = self.compressor.store(&chunk.records, &mut compressed);
        let (stored, name) = match stored {
            Ok(stored) => (stored, self.compressor.kind().mcap_name()),
            Err(e) => {
                self.compressed = compressed;
                return Err(e);
            }
        };
        let chunk_start = self.pos;
        let mut head = Vec::with_capacity(64);
        head.extend_from_slice(&start.to_le_bytes());
        head.extend_from_slice(&end.to_le_bytes());
        head.extend_from_slice(&(chunk.records.len() as u64).to_le_bytes());
        head.extend_from_slice(&uncompressed_crc.to_le_bytes());
        head.extend_from_slice(&(name.len() as u32).to_le_bytes());
        head.extend_from_slice(name.as_bytes());
        head.extend_from_slice(&(stored.len() as u64).to_le_bytes());
        let written = self.record(op::CHUNK, &[&head, stored]);
        let compressed_size = stored.len() as u64;
        self.compressed = compressed;
        written?;
        let chunk_length = self.pos - chunk_start;
        let index_start = self.pos;
        let mut offsets = BTreeMap::new();
        let mut index = Vec::new();
        for (slot, records) in chunk.index.iter().enumerate() {
            if records.is_empty() {
                continue;
            }
            let channel_id = slot as u16 + 1;
            offsets.insert(channel_id, self.pos);
            message_index_body(channel_id, records, &mut index);
            self.record(op::MESSAGE_INDEX, &[&index])?;
        }
        self.chunk_indexes.push(ChunkIndex {
            message_start_time: start,
            message_end_time: end,
            chunk_start_offset: chunk_start,
            chunk_length,
            message_index_offsets: offsets,
            message_index_length: self.pos - index_start,
            compression: name.into(),
            compressed_size,
            uncompressed_size: chunk.records.len() as u64,
        });
        Ok(())
    }

    /// Closes the open chunk and flushes everything written to the file.
    pub fn flush(&mut self) -> io::Result<()> {
        self.close_chunk()?;
        self.w.flush()
    }

    /// Closes the open chunk, writes DataEnd, the summary, the Footer and the magic, flushes,
    /// and gives the file back.
    pub fn finish(mut self) -> io::Result<W> {
        self.close_chunk()?;
        let crc = std::mem::replace(&mut self.data_crc, crc32fast::Hasher::new()).finalize();
        self.record(
            op::DATA_END,
            &[&body(&DataEnd {
                data_section_crc: crc,
            })],
        )?;
        // From here `data_crc` is the summary's CRC: from its start through the Footer's
        // summary offset.
        self.data_crc = crc32fast::Hasher::new();
        let summary_start = self.pos;
        let mut offsets = Vec::new();
        for (opcode, bodies) in self.summary_groups() {
            let start = self.pos;
            for b in &bodies {
                self.record(opcode, &[b])?;
            }
            if self.pos > start {
                offsets.push(SummaryOffset {
                    group_opcode: opcode,
                    group_start: start,
                    group_length: self.pos - start,
                });
            }
        }
        let summary_offset_start = self.pos;
        for g in &offsets {
            self.record(op::SUMMARY_OFFSET, &[&body(g)])?;
        }
        self.footer(summary_start, summary_offset_start)?;
        self.w.flush()?;
        Ok(self.w)
    }

    /// The summary's groups in the spec's order, each record's body serialized: schemas,
    /// channels, statistics, chunk indexes, attachment indexes, metadata indexes.
    fn summary_groups(&mut self) -> Vec<(u8, Vec<Vec<u8>>)> {
        let chunks = &self.chunk_indexes;
        let message_start_time = chunks.iter().map(|c| c.message_start_time).min();
        let message_end_time = chunks.iter().map(|c| c.message_end_time).max();
        let stats = Statistics {
            message_count: self.message_counts.iter().sum(),
            schema_count: self.schemas.len() as u16,
            channel_count: self.channels.len() as u32,
            attachment_count: self.attachment_indexes.len() as u32,
            metadata_count: self.metadata_indexes.len() as u32,
            chunk_count: self.chunk_indexes.len() as u32,
            message_start_time: message_start_time.unwrap_or(0),
            message_end_time: message_end_time.unwrap_or(0),
            // The channels that carry messages, as the mcap crate's writer counts them.
            channel_message_counts: self
                .message_counts
                .iter()
                .enumerate()
                .filter(|(_, n)| **n > 0)
                .map(|(slot, n)| (slot as u16 + 1, *n))
                .collect(),
        };
        vec![
            (
                op::SCHEMA,
                self.schemas
                    .iter()
                    .map(|(h, d)| schema_body(h, d))
                    .collect(),
            ),
            (op::CHANNEL, bodies(&self.channels)),
            (op::STATISTICS, vec![body(&stats)]),
            (op::CHUNK_INDEX, bodies(&self.chunk_indexes)),
            (op::ATTACHMENT_INDEX, bodies(&self.attachment_indexes)),
            (op::METADATA_INDEX, bodies(&self.metadata_indexes)),
        ]
    }

    /// The Footer (the summary's start, its offsets' start, and the summary's CRC, which
    /// covers the Footer's opcode, length and both offsets) and the closing magic.
    fn footer(&mut self, summary_start: u64, summary_offset_start: u64) -> io::Result<()> {
        let mut head = [0u8; 25];
        head[0] = op::FOOTER;
        head[1..9].copy_from_slice(&20u64.to_le_bytes());
        head[9..17].copy_from_slice(&summary_start.to_le_bytes());
        head[17..25].copy_from_slice(&summary_offset_start.to_le_bytes());
        self.raw(&head)?;
        let crc = self.data_crc.clone().finalize();
        self.raw(&crc.to_le_bytes())?;
        self.raw(mcap::MAGIC)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Messages as (channel id, log time \[ns\], data).
    type Sent = Vec<(u16, u64, Vec<u8>)>;

    /// A file of three channels (two sharing a schema, one registered twice), an attachment,
    /// metadata and 5 000 messages in chunks of 4 KiB stored with `compression`.
    fn sample(compression: Compression) -> (Vec<u8>, Sent) {
        let mut f = McapFile::new(Vec::new(), 4096, compression).unwrap();
        let s = f.add_schema("s", "jsonschema", b"{}").unwrap();
        assert_eq!(f.add_schema("s", "jsonschema", b"{}").unwrap(), s);
        let none = BTreeMap::new();
        let a = f.add_channel(s, "/a", "json", &none).unwrap();
        let b = f.add_channel(s, "/b", "json", &none).unwrap();
        assert_eq!(f.add_channel(s, "/a", "json", &none).unwrap(), a);
        f.attach("scenario.toml", "application/toml", b"x = 1", 0, 0)
            .unwrap();
        let mut sent = Vec::new();
        for k in 0..5000u64 {
            let ch = if k % 3 == 0 { b } else { a };
            let data = format!("{{\"k\": {k}}}").into_bytes();
            f.write_message(ch, k as u32 + 1, 1000 * k, 1000 * k, &data)
                .unwrap();
            sent.push((ch, 1000 * k, data));
        }
        let late = f
            .add_schema("late", "jsonschema", b"{\"type\": \"object\"}")
            .unwrap();
        let c = f.add_channel(late, "/c", "json", &none).unwrap();
        f.write_message(c, 1, 5_000_000, 5_000_000, b"{}").unwrap();
        sent.push((c, 5_000_000, b"{}".to_vec()));
        f.write_metadata(&Metadata {
            name: "rwsim".into(),
            metadata: [("k".to_string(), "v".to_string())].into(),
        })
        .unwrap();
        (f.finish().unwrap(), sent)
    }

    /// A file that fails once it holds `room` bytes (a full disk).
    struct Full {
        room: usize,
        held: usize,
    }

    impl Write for Full {
        fn write(&mut self, b: &[u8]) -> io::Result<usize> {
            if self.held + b.len() > self.room {
                return Err(io::Error::other("no space left on device"));
            }
            self.held += b.len();
            Ok(b.len())
        }
        fn flush(&mut self) -> io::Result<()> {
            Ok(())
        }
    }

    /// A chunk whose write failed leaves the writer usable: the error is returned, and the
    /// messages after it are taken or refused with an error, never a panic.
    #[test]
    fn a_failed_chunk_write_is_an_error_and_the_writer_stays_usable() {
        let mut f = McapFile::new(Full { room: 600, held: 0 }, 1024, Compression::Zstd).unwrap();
        let s = f.add_schema("s", "jsonschema", b"{}").unwrap();
        let a = f.add_channel(s, "/a", "json", &BTreeMap::new()).unwrap();
        let mut errors = 0;
        for k in 0..2000u64 {
            let data = format!("{{\"k\": {k}}}");
            if let Err(e) = f.write_message(a, k as u32 + 1, k, k, data.as_bytes()) {
                assert!(e.to_string().contains("no space"), "{e}");
                errors += 1;
            }
        }
        assert!(errors > 5, "{errors}");
        assert!(f.finish().is_err());
    }

    /// What the mcap crate's reader (its own parser, CRCs checked) finds in the file, zstd or
    /// uncompressed: every message in order on its channel, the summary's statistics and
    /// indexes, each chunk's compression as asked, each message index pointing at its message
    /// in the decompressed chunk, the attachment (its CRC) and the metadata.
    #[test]
    fn the_mcap_crates_reader_reads_back_what_was_written() {
        for compression in [Compression::Zstd, Compression::None] {
            reads_back(compression);
        }
    }

    fn reads_back(compression: Compression) {
        let (bytes, sent) = sample(compression);
        let got: Sent = mcap::MessageStream::new(&bytes)
            .unwrap()
            .map(|m| {
                let m = m.unwrap();
                (m.channel.id, m.log_time, m.data.into_owned())
            })
            .collect();
        assert_eq!(got, sent);
        let s = mcap::Summary::read(&bytes).unwrap().expect("a summary");
        let st = s.stats.as_ref().unwrap();
        assert_eq!(st.message_count, sent.len() as u64);
        assert_eq!((st.schema_count, st.channel_count), (2, 3));
        assert_eq!((st.attachment_count, st.metadata_count), (1, 1));
        assert_eq!(st.chunk_count as usize, s.chunk_indexes.len());
        assert!(s.chunk_indexes.len() > 10, "{}", s.chunk_indexes.len());
        assert_eq!((st.message_start_time, st.message_end_time), (0, 5_000_000));
        assert_eq!(s.channels[&3].topic, "/c");
        let mut indexed = 0;
        for ci in &s.chunk_indexes {
            assert_eq!(ci.compression, compression.mcap_name());
            match compression {
                Compression::Zstd => assert!(ci.compressed_size < ci.uncompressed_size),
                Compression::None => assert_eq!(ci.compressed_size, ci.uncompressed_size),
            }
            for (ch, entries) in s.read_message_indexes(&bytes, ci).unwrap() {
                for e in entries {
                    let m = s.seek_message(&bytes, ci, &e).unwrap();
                    assert_eq!((m.channel.id, m.log_time), (ch.id, e.log_time));
                    indexed += 1;
                }
            }
        }
        assert_eq!(indexed, sent.len());
        let a = mcap::read::attachment(&bytes, &s.attachment_indexes[0]).unwrap();
        assert_eq!(
            (a.name.as_str(), &a.data[..]),
            ("scenario.toml", &b"x = 1"[..])
        );
        let m = mcap::read::metadata(&bytes, &s.metadata_indexes[0]).unwrap();
        assert_eq!(m.metadata["k"], "v");
    }

    /// A message on a channel that was never added is refused, not written.
    #[test]
    fn a_message_on_an_unknown_channel_is_refused() {
        let mut f = McapFile::new(Vec::new(), 4096, Compression::Zstd).unwrap();
        let s = f.add_schema("s", "jsonschema", b"{}").unwrap();
        let a = f.add_channel(s, "/a", "json", &BTreeMap::new()).unwrap();
        for bad in [0, a + 1] {
            let e = f.write_message(bad, 1, 0, 0, b"{}").unwrap_err();
            assert_eq!(e.kind(), io::ErrorKind::InvalidInput, "{e}");
        }
        f.write_message(a, 1, 0, 0, b"{}").unwrap();
    }

    /// The data section's CRC (DataEnd: every byte before it, the magic included) and the
    /// summary's (the Footer: from the summary's start through the Footer's second offset),
    /// recomputed over the byte ranges the spec names.
    #[test]
    fn the_data_and_summary_crcs_cover_what_the_spec_says() {
        let (bytes, _) = sample(Compression::Zstd);
        let n = bytes.len();
        let u64_at = |i: usize| u64::from_le_bytes(bytes[i..i + 8].try_into().unwrap());
        let u32_at = |i: usize| u32::from_le_bytes(bytes[i..i + 4].try_into().unwrap());
        // The Footer: opcode, length 20, summary start, summary offset start, CRC; the magic.
        let footer = n - 8 - 29;
        assert_eq!((bytes[footer], u64_at(footer + 1)), (op::FOOTER, 20));
        let summary_start = u64_at(footer + 9) as usize;
        assert_eq!(
            u32_at(footer + 25),
            crc32fast::hash(&bytes[summary_start..footer + 25])
        );
        // DataEnd is the record just before the summary: opcode, length 4, CRC.
        let data_end = summary_start - 13;
        assert_eq!((bytes[data_end], u64_at(data_end + 1)), (op::DATA_END, 4));
        assert_eq!(u32_at(data_end + 9), crc32fast::hash(&bytes[..data_end]));
    }

    /// A file cut after any of its flushed chunks (a killed run) streams up to that chunk,
    /// zstd or uncompressed: every chunk reaches the writer whole, with its true lengths.
    #[test]
    fn a_file_cut_after_a_flushed_chunk_streams_its_messages() {
        for compression in [Compression::Zstd, Compression::None] {
            cut_after_flushes(compression);
        }
    }

    fn cut_after_flushes(compression: Compression) {
        /// Keeps what was written at each flush.
        #[derive(Default)]
        struct Flushes {
            bytes: Vec<u8>,
            at: Vec<usize>,
        }
        impl Write for Flushes {
            fn write(&mut self, b: &[u8]) -> io::Result<usize> {
                self.bytes.extend_from_slice(b);
                Ok(b.len())
            }
            fn flush(&mut self) -> io::Result<()> {
                self.at.push(self.bytes.len());
                Ok(())
            }
        }
        let mut f = McapFile::new(Flushes::default(), 4096, compression).unwrap();
        let s = f.add_schema("s", "jsonschema", b"{}").unwrap();
        let a = f.add_channel(s, "/a", "json", &BTreeMap::new()).unwrap();
        for k in 0..3000u64 {
            f.write_message(a, k as u32 + 1, k, k, format!("{k:08}").as_bytes())
                .unwrap();
        }
        let out = f.finish().unwrap();
        assert!(out.at.len() > 5);
        let mut last = 0;
        for &cut in &out.at[..out.at.len() - 1] {
            let n = mcap::MessageStream::new_with_options(
                &out.bytes[..cut],
                mcap::read::Options::IgnoreEndMagic.into(),
            )
            .unwrap()
            .take_while(|m| m.is_ok())
            .count();
            assert!(n > last, "{compression:?} cut at {cut}: {n} messages");
            last = n;
        }
    }
}
