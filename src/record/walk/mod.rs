//! The one MCAP record walker: every reader of recordings (inspect, verify, diff `--samples`,
//! recover, the Python `read_recording`) streams a file through it, holding one record (and one
//! decompressed chunk) at a time, never the file.
//!
//! An MCAP file is the magic `\x89MCAP0\r\n` ([`mcap::MAGIC`]), records
//! `[opcode: u8][length: u64 LE][body]` ([`mcap::records::op`], each body parsed by
//! [`mcap::parse_record`]), then the magic again. Every length is bounded before anything is
//! allocated: a record by the bytes left in the file and by [`RECORD_LIMIT_BYTES`]
//! ([`ATTACHMENT_LIMIT_BYTES`] for an attachment), a chunk's uncompressed size by
//! [`max_uncompressed_bytes`] of its compressed one.
//!
//! Every CRC of the format is checked as the bytes pass:
//! - a chunk's: CRC-32 of its records, uncompressed, against `uncompressed_crc`;
//! - an attachment's: CRC-32 of the record's fields before it;
//! - the data section's, in the data-end record: CRC-32 of every byte before that record;
//! - the summary section's, in the footer: CRC-32 from the summary's start through the
//!   footer's `summary_offset_start`.
//!
//! A CRC of 0 means none was written. A chunk or attachment that fails is skipped and named in
//! [`Head::crc_failures`]; the walk goes on. A file that stops inside a record (a killed
//! writer), or a record whose lengths cannot be right, ends the walk there: everything before
//! it was read, and [`End`] says where and why.

mod checks;
mod head;

pub use checks::max_uncompressed_bytes;
pub use head::{End, Head, Message, NotMcap};

use checks::{attachment_crc, implausible_chunk, uncompressed};
use head::absorb;
use mcap::records::{op, Record};
use std::io::Read;

/// No record of an rwsim recording but an attachment comes near this size \[bytes\]: 64 MiB
/// (its chunks hold 64 KiB of messages); a larger claim is damage.
pub const RECORD_LIMIT_BYTES: u64 = 64 << 20;

/// The largest attachment read \[bytes\]: the largest sound a scenario may name
/// ([`crate::files::MAX_BINARY_BYTES`]), which a recording carries whole.
pub const ATTACHMENT_LIMIT_BYTES: u64 = crate::files::MAX_BINARY_BYTES;

/// Where the current message's payload lies.
#[derive(Debug, Clone, Copy)]
enum Held {
    Chunk,
    Body,
}

/// The walker over an MCAP byte stream `R` of known size.
pub struct Walker<R> {
    src: R,
    len: u64,
    /// Bytes consumed.
    pos: u64,
    /// CRC-32 of every byte consumed, until the data-end record.
    data_crc: Option<crc32fast::Hasher>,
    /// Where the summary section starts (right after the data-end record) and its CRC-32 so far.
    summary_crc: Option<(u64, crc32fast::Hasher)>,
    /// The current top-level record's body.
    body: Vec<u8>,
    /// The records of the current chunk, uncompressed, the next one's offset, and the
    /// chunk's own offset in the file.
    chunk: Vec<u8>,
    chunk_at: usize,
    chunk_pos: u64,
    in_chunk: bool,
    /// The footer was read (with its summary section's start, 0 for none).
    footer: Option<u64>,
    /// Why a record of the summary section does not parse, if one does not (the messages are
    /// all read by then: the walk goes on, the file is not complete).
    summary_broken: Option<String>,
    /// The read error that is not the file's end, if one stopped the walk.
    read_error: Option<std::io::Error>,
    head: Head,
    end: Option<End>,
}

impl Walker<std::io::BufReader<std::fs::File>> {
    /// A walker over the regular file `path` (a FIFO, a link to elsewhere, a missing file are
    /// refused as [`crate::files::open_input`] does), or why it is not an MCAP file.
    pub fn open(path: &std::path::Path) -> Result<Self, crate::files::FileError> {
        let (f, len) = crate::files::open_input(path)?;
        Walker::new(std::io::BufReader::with_capacity(1 << 16, f), len)
            .map_err(|e| crate::files::FileError::refused(path, e.to_string()))
    }
}

impl<R: Read> Walker<R> {
    /// A walker over `src`, which holds `len` bytes; refused unless they start with the MCAP
    /// magic.
    pub fn new(src: R, len: u64) -> Result<Self, NotMcap> {
        let mut w = Self {
            src,
            len,
            pos: 0,
            data_crc: Some(crc32fast::Hasher::new()),
            summary_crc: None,
            body: Vec::new(),
            chunk: Vec::new(),
            chunk_at: 0,
            chunk_pos: 0,
            in_chunk: false,
            footer: None,
            summary_broken: None,
            read_error: None,
            head: Head::default(),
            end: None,
        };
        let magic = mcap::MAGIC.len();
        let mut start = vec![0u8; magic];
        if len < magic as u64 || w.take(&mut start).is_err() || start != mcap::MAGIC {
            return Err(NotMcap);
        }
        w.hash(&start);
        Ok(w)
    }

    /// What the walk has read so far, but the messages.
    pub fn head(&self) -> &Head {
        &self.head
    }

    /// How the walk ended, once [`Walker::next`] has returned `None`.
    pub fn end(&self) -> Option<&End> {
        self.end.as_ref()
    }

    /// Walks to the end and returns what was read and how it ended (for a caller done with the
    /// messages).
    pub fn finish(mut self) -> (Head, End) {
        while self.next().is_some() {}
        let end = self.end.take().expect("a finished walk has its end");
        (self.head, end)
    }

    /// The next message in file order, with everything but the messages read so far (its
    /// channel and schema among them), or `None` at the end of the walk ([`Walker::end`]).
    #[allow(clippy::should_implement_trait)]
    pub fn next(&mut self) -> Option<(Message<'_>, &Head)> {
        let (channel, log_time, held, from) = self.advance()?;
        let data = match held {
            Held::Chunk => &self.chunk[from..self.chunk_at],
            Held::Body => &self.body[from..],
        };
        let m = Message {
            channel,
            log_time,
            data,
        };
        Some((m, &self.head))
    }

    /// Steps to the next message: its channel, log time, and where its payload is (from
    /// `from` to the end of the record).
    fn advance(&mut self) -> Option<(u16, u64, Held, usize)> {
        while self.end.is_none() {
            if self.in_chunk {
                match self.next_in_chunk() {
                    Ok(Some((c, t, from))) => return Some((c, t, Held::Chunk, from)),
                    Ok(None) => self.in_chunk = false,
                    Err(why) => self.stop_damaged(self.chunk_pos, why),
                }
                continue;
            }
            if let Some(m) = self.next_top_level() {
                return Some(m);
            }
        }
        None
    }

    /// The next message inside the current chunk: (channel, log time, payload offset), or
    /// `None` after its last record; an error where a record does not fit or parse.
    fn next_in_chunk(&mut self) -> Result<Option<(u16, u64, usize)>, String> {
        while self.chunk_at < self.chunk.len() {
            let at = self.chunk_at;
            let rest = &self.chunk[at..];
            let Some(header) = rest.get(..9) else {
                return Err(format!(
                    "a record header inside the chunk at byte {} is cut off",
                    self.chunk_pos
                ));
            };
            let opcode = header[0];
            let len = u64::from_le_bytes(header[1..9].try_into().expect("8 bytes"));
            let end = (at as u64 + 9).saturating_add(len);
            if end > self.chunk.len() as u64 {
                return Err(format!(
                    "a record inside the chunk at byte {} claims {len} bytes, more than the chunk holds",
                    self.chunk_pos
                ));
            }
            let (from, end) = (at + 9, end as usize);
            self.chunk_at = end;
            let body = &self.chunk[from..end];
            let record = mcap::parse_record(opcode, body).map_err(|e| e.to_string())?;
            if let Some((c, t, data_len)) = absorb(&mut self.head, record)? {
                return Ok(Some((c, t, end - data_len)));
            }
        }
        Ok(None)
    }

    /// Reads the next top-level record; a message outside a chunk is returned. Ends the walk
    /// at the closing magic, at the end of the file, or where a record cannot be read.
    fn next_top_level(&mut self) -> Option<(u16, u64, Held, usize)> {
        let pos = self.pos;
        if self.len - pos == mcap::MAGIC.len() as u64 && self.footer.is_some() {
            self.closing_magic(pos);
            return None;
        }
        let header = self.read_record(pos)?;
        // The section CRCs before this record, which the data end and the footer check.
        let data_crc_before = self.data_crc.as_ref().map(|h| h.clone().finalize());
        let summary_crc_before = self.summary_crc.clone();
        let body = std::mem::take(&mut self.body);
        self.hash(&header);
        self.hash(&body);
        self.body = body;
        match header[0] {
            op::CHUNK => self.open_chunk(pos),
            op::ATTACHMENT => match attachment_crc(&self.body) {
                Err(why) => {
                    let failure = format!("attachment at byte {pos}: {why}");
                    self.head.crc_failures.push(failure);
                    None
                }
                Ok(()) => self.parse_top_level(pos, op::ATTACHMENT),
            },
            op::DATA_END => {
                self.data_end(pos, data_crc_before);
                None
            }
            op::FOOTER => {
                self.footer_read(pos, &header, summary_crc_before);
                self.parse_top_level(pos, op::FOOTER)
            }
            opcode => self.parse_top_level(pos, opcode),
        }
    }

    /// The record at `pos` read into `self.body`, its header returned; `None` (the walk
    /// ended) where it is cut off or claims more than [`RECORD_LIMIT_BYTES`]
    /// ([`ATTACHMENT_LIMIT_BYTES`]).
    fn read_record(&mut self, pos: u64) -> Option<[u8; 9]> {
        let left = self.len - pos;
        let mut header = [0u8; 9];
        if left < 9 || self.take(&mut header).is_err() {
            self.stop_cut(pos);
            return None;
        }
        let len = u64::from_le_bytes(header[1..].try_into().expect("8 bytes"));
        if len > left - 9 {
            self.stop_cut(pos);
            return None;
        }
        let limit = match header[0] {
            op::ATTACHMENT => ATTACHMENT_LIMIT_BYTES,
            _ => RECORD_LIMIT_BYTES,
        };
        if len > limit {
            let why = format!("a record of {len} bytes, where at most {limit} are read");
            self.stop(pos, format!("damaged at byte {pos}: {why}"), false);
            return None;
        }
        let mut body = std::mem::take(&mut self.body);
        body.resize(len as usize, 0);
        let read = self.take(&mut body);
        self.body = body;
        if read.is_err() {
            self.stop_cut(pos);
            return None;
        }
        Some(header)
    }

    /// The last 8 bytes, after the footer at `pos`: the closing magic ends a complete file,
    /// if its summary section reads.
    fn closing_magic(&mut self, pos: u64) {
        let mut tail = vec![0u8; mcap::MAGIC.len()];
        let is_magic = self.take(&mut tail).is_ok() && tail == mcap::MAGIC;
        let broken = self.summary_broken.take();
        match (is_magic, broken, self.footer) {
            (true, Some(why), _) => {
                self.stop_at_end(format!("damaged: its summary section does not read: {why}"))
            }
            (true, None, Some(start)) if start != 0 => self.finish_complete(),
            (true, None, _) => {
                self.stop_at_end("the file has no summary section (no index)".into())
            }
            (false, ..) => {
                let why = "the file does not end with the MCAP magic".into();
                self.stop(pos, why, false)
            }
        }
    }

    /// The data-end record at `pos` (in `self.body`): its CRC checked against `before`, the
    /// CRC of every byte before it; the summary section starts after it.
    fn data_end(&mut self, pos: u64, before: Option<u32>) {
        let saved = self
            .body
            .get(..4)
            .map_or(0, |b| u32::from_le_bytes(b.try_into().expect("4 bytes")));
        let actual = before.unwrap_or(saved);
        if saved != 0 && saved != actual && self.head.crc_failures.is_empty() {
            self.head.crc_failures.push(format!(
                "the data section's CRC (at byte {pos}) does not match: a record outside the chunks is damaged"
            ));
        }
        self.data_crc = None;
        self.summary_crc = Some((self.pos, crc32fast::Hasher::new()));
    }

    /// A top-level record parsed and taken in; a message is returned.
    fn parse_top_level(&mut self, pos: u64, opcode: u8) -> Option<(u16, u64, Held, usize)> {
        let parsed = mcap::parse_record(opcode, &self.body)
            .map_err(|e| e.to_string())
            .and_then(|r| absorb(&mut self.head, r));
        match parsed {
            Ok(Some((c, t, data_len))) => Some((c, t, Held::Body, self.body.len() - data_len)),
            Ok(None) => None,
            Err(why) if self.data_crc.is_none() => {
                self.summary_broken
                    .get_or_insert(format!("the record at byte {pos}: {why}"));
                None
            }
            Err(why) => {
                self.stop_damaged(pos, why);
                None
            }
        }
    }

    /// The chunk record at `pos` (in `self.body`) checked and decompressed for
    /// [`Walker::next_in_chunk`]; one whose lengths cannot be right ends the walk, one whose
    /// CRC fails is skipped.
    fn open_chunk(&mut self, pos: u64) -> Option<(u16, u64, Held, usize)> {
        let parsed = mcap::parse_record(op::CHUNK, &self.body);
        let (header, records) = match parsed {
            Ok(Record::Chunk { header, data }) => (header, data),
            Ok(_) => unreachable!("a chunk opcode parses as a chunk"),
            Err(e) => {
                self.stop(pos, format!("damaged at byte {pos}: {e}"), false);
                return None;
            }
        };
        if let Some(why) = implausible_chunk(&header, records.len() as u64) {
            self.stop(pos, format!("damaged at byte {pos}: {why}"), false);
            return None;
        }
        match uncompressed(&header, &records) {
            Ok(data) => {
                self.chunk = data;
                self.chunk_at = 0;
                self.chunk_pos = pos;
                self.in_chunk = true;
            }
            Err(why) => self
                .head
                .crc_failures
                .push(format!("chunk at byte {pos}: {why}")),
        }
        None
    }

    /// The footer at `pos` (in `self.body`): its summary CRC checked against the summary
    /// section read since the data-end record.
    fn footer_read(
        &mut self,
        pos: u64,
        header: &[u8; 9],
        summary: Option<(u64, crc32fast::Hasher)>,
    ) {
        let field = |at: usize, n: usize| self.body.get(at..at + n);
        let (Some(start), Some(saved)) = (field(0, 8), field(16, 4)) else {
            return;
        };
        let start = u64::from_le_bytes(start.try_into().expect("8 bytes"));
        let saved = u32::from_le_bytes(saved.try_into().expect("4 bytes"));
        self.footer = Some(start);
        if saved == 0 || start == 0 {
            return;
        }
        let failure = match summary {
            Some((from, mut h)) if from == start => {
                h.update(header);
                h.update(&self.body[..16]);
                let actual = h.finalize();
                (actual != saved).then(|| format!(
                    "the summary section's CRC does not match ({actual:08x} where the footer stores {saved:08x}): its index is damaged"
                ))
            }
            Some((from, _)) => Some(format!(
                "the footer puts the summary section at byte {start}, where the data section ends at byte {from}"
            )),
            None => Some(format!(
                "the footer at byte {pos} has no data-end record before it"
            )),
        };
        self.head.crc_failures.extend(failure);
    }

    /// Fills `buf` from the source, counting the bytes.
    fn take(&mut self, buf: &mut [u8]) -> std::io::Result<()> {
        self.src.read_exact(buf).inspect_err(|e| {
            if e.kind() != std::io::ErrorKind::UnexpectedEof {
                self.read_error = Some(std::io::Error::new(e.kind(), e.to_string()));
            }
        })?;
        self.pos += buf.len() as u64;
        Ok(())
    }

    /// Adds `bytes` to the running section CRCs.
    fn hash(&mut self, bytes: &[u8]) {
        if let Some(h) = &mut self.data_crc {
            h.update(bytes);
        }
        if let Some((_, h)) = &mut self.summary_crc {
            h.update(bytes);
        }
    }

    fn finish_complete(&mut self) {
        self.end = Some(End {
            complete: true,
            file_bytes: self.len,
            whole_bytes: self.len,
            cut: None,
            damaged: false,
        });
    }

    /// Ends the walk at the file's end, every record read, the file not complete (why).
    fn stop_at_end(&mut self, why: String) {
        self.end = Some(End {
            complete: false,
            file_bytes: self.len,
            whole_bytes: self.len,
            cut: Some(why),
            damaged: true,
        });
    }

    /// Ends the walk before the record at `pos`: the file ends there or inside it.
    fn stop_cut(&mut self, pos: u64) {
        let len = self.len;
        let why = if let Some(e) = self.read_error.take() {
            format!("the file cannot be read at byte {pos}: {e}")
        } else if pos == len {
            format!("the file ends after its last whole record, at byte {pos}, without its summary section (the writer was stopped)")
        } else {
            format!(
                "the file stops inside a record at byte {pos} of {len} ({} bytes unreadable)",
                len - pos
            )
        };
        self.end = Some(End {
            complete: false,
            file_bytes: len,
            whole_bytes: pos,
            cut: Some(why),
            damaged: false,
        });
    }

    /// Ends the walk at the record at `pos`, which cannot be read (why).
    fn stop(&mut self, pos: u64, why: String, damaged: bool) {
        let unread = self.len - pos;
        let cut = if damaged {
            format!("damaged: the reading stopped: {why}")
        } else {
            format!("{why}; {unread} bytes after it unread")
        };
        self.end = Some(End {
            complete: false,
            file_bytes: self.len,
            whole_bytes: pos,
            cut: Some(cut),
            damaged,
        });
    }

    /// Ends the walk at a record that does not parse inside the file.
    fn stop_damaged(&mut self, pos: u64, why: String) {
        self.in_chunk = false;
        self.stop(pos, why, true);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::BTreeMap;

    /// A small recording made with the mcap crate: two channels, messages in zstd chunks of
    /// about 1 kB, an attachment and metadata.
    fn recording() -> Vec<u8> {
        let mut w = mcap::WriteOptions::new()
            .chunk_size(Some(1024))
            .create(std::io::Cursor::new(Vec::new()))
            .unwrap();
        let s = w.add_schema("s", "jsonschema", b"{}").unwrap();
        let a = w.add_channel(s, "/a", "json", &BTreeMap::new()).unwrap();
        let b = w.add_channel(s, "/b", "json", &BTreeMap::new()).unwrap();
        for i in 0..200u64 {
            let header = mcap::records::MessageHeader {
                channel_id: if i % 3 == 0 { b } else { a },
                sequence: i as u32,
                log_time: i * 1000,
                publish_time: i * 1000,
            };
            w.write_to_known_channel(&header, format!("{{\"i\":{i}}}").as_bytes())
                .unwrap();
        }
        w.attach(&mcap::Attachment {
            log_time: 0,
            create_time: 0,
            name: "x".into(),
            media_type: "text/plain".into(),
            data: std::borrow::Cow::Borrowed(b"hello"),
        })
        .unwrap();
        w.finish().unwrap();
        w.into_inner().into_inner()
    }

    /// (topic, log time, payload) of each message.
    type Messages = Vec<(String, u64, Vec<u8>)>;

    fn walk(bytes: &[u8]) -> (Messages, Head, End) {
        let mut w = Walker::new(bytes, bytes.len() as u64).unwrap();
        let mut out = Vec::new();
        while let Some((m, head)) = w.next() {
            let topic = head.topic(m.channel).to_string();
            out.push((topic, m.log_time, m.data.to_vec()));
        }
        let (h, e) = w.finish();
        (out, h, e)
    }

    #[test]
    fn an_intact_file_reads_whole_and_complete() {
        let bytes = recording();
        let (msgs, head, end) = walk(&bytes);
        assert_eq!(msgs.len(), 200);
        assert_eq!(msgs.iter().filter(|m| m.0 == "/b").count(), 67);
        assert_eq!(msgs[5], ("/a".into(), 5000, b"{\"i\":5}".to_vec()));
        assert!(end.complete, "{end:?}");
        assert_eq!(end.whole_bytes, bytes.len() as u64);
        assert!(head.crc_failures.is_empty());
        assert_eq!(head.attachments["x"].1, b"hello");
        // The mcap crate's own reader sees the same messages.
        let theirs: Vec<u64> = mcap::MessageStream::new(&bytes)
            .unwrap()
            .map(|m| m.unwrap().log_time)
            .collect();
        assert_eq!(theirs, msgs.iter().map(|m| m.1).collect::<Vec<_>>());
    }

    #[test]
    fn a_cut_file_reads_up_to_its_last_whole_record() {
        let bytes = recording();
        for cut in [bytes.len() - 1, bytes.len() / 2, 9] {
            let (msgs, _, end) = walk(&bytes[..cut]);
            assert!(!end.complete);
            assert!(end.whole_bytes <= cut as u64);
            assert!(
                end.cut
                    .as_deref()
                    .unwrap()
                    .contains("stops inside a record")
                    || end
                        .cut
                        .as_deref()
                        .unwrap()
                        .contains("ends after its last whole record")
            );
            assert!(msgs.len() <= 200);
        }
    }

    #[test]
    fn a_chunk_whose_crc_fails_is_skipped_and_named() {
        let mut bytes = recording();
        // The last byte of the second chunk's compressed records (the first holds the
        // schema and the channels, without which no message after it is read).
        let chunks: Vec<usize> = {
            let (mut p, mut at) = (8usize, Vec::new());
            while p + 9 <= bytes.len() && bytes[p] != op::DATA_END {
                if bytes[p] == op::CHUNK {
                    at.push(p);
                }
                p += 9 + u64::from_le_bytes(bytes[p + 1..p + 9].try_into().unwrap()) as usize;
            }
            at
        };
        assert!(chunks.len() > 3, "{chunks:?}");
        let first_chunk = chunks[1];
        let len = u64::from_le_bytes(bytes[first_chunk + 1..first_chunk + 9].try_into().unwrap());
        let last = first_chunk + 9 + len as usize - 1;
        bytes[last] ^= 0x55;
        let (msgs, head, end) = walk(&bytes);
        assert!(
            msgs.len() < 200 && !msgs.is_empty(),
            "{} {:?} {:?}",
            msgs.len(),
            head.crc_failures,
            end
        );
        assert_eq!(head.crc_failures.len(), 1, "{:?}", head.crc_failures);
        assert!(head.crc_failures[0].starts_with(&format!("chunk at byte {first_chunk}:")));
        assert!(end.complete, "the framing is intact: {end:?}");
    }

    #[test]
    fn a_length_past_the_file_is_a_cut_not_an_allocation() {
        let mut bytes = recording();
        let p = 8usize;
        bytes[p + 1..p + 9].copy_from_slice(&(RECORD_LIMIT_BYTES + 1).to_le_bytes());
        // The claim is larger than the file: the file is cut there.
        let (msgs, _, end) = walk(&bytes);
        assert!(msgs.is_empty() && !end.complete && end.whole_bytes == 8);
    }

    #[test]
    fn not_mcap_is_refused() {
        assert!(Walker::new(&b"hello world"[..], 11).is_err());
        assert!(Walker::new(&b""[..], 0).is_err());
    }
}
