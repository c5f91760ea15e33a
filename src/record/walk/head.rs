//! What a walk reads and yields: everything but the messages ([`Head`]), each message
//! ([`Message`]), and how the walk ended ([`End`]).

use crate::record::read::{ChannelRecord, SchemaRecord};
use mcap::records::Record;
use std::collections::BTreeMap;

/// Everything but the messages that a walk has read so far.
#[derive(Debug, Clone, Default)]
pub struct Head {
    /// Schemas by id.
    pub schemas: BTreeMap<u16, SchemaRecord>,
    /// Channels by id.
    pub channels: BTreeMap<u16, ChannelRecord>,
    /// Metadata records by name.
    pub metadata: BTreeMap<String, BTreeMap<String, String>>,
    /// Attachments by name: (media type, data).
    pub attachments: BTreeMap<String, (String, Vec<u8>)>,
    /// The chunks and attachments skipped because their CRC failed (or their data does not
    /// decompress), and the sections whose CRC does not match, each with its byte offset.
    pub crc_failures: Vec<String>,
}

impl Head {
    /// The topic of channel `id` ("" for an unknown one).
    pub fn topic(&self, id: u16) -> &str {
        self.channels.get(&id).map_or("", |c| c.topic.as_str())
    }

    /// The schema name of channel `id` ("" without a schema).
    pub fn schema_name(&self, id: u16) -> &str {
        self.channels
            .get(&id)
            .and_then(|c| self.schemas.get(&c.schema_id))
            .map_or("", |s| s.name.as_str())
    }
}

/// How a walk ended.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct End {
    /// The file ends properly: a footer naming a summary section that reads, then the closing
    /// magic, and nothing stopped the walk (CRC failures are in [`Head::crc_failures`]).
    pub complete: bool,
    /// The file's size \[bytes\].
    pub file_bytes: u64,
    /// Bytes up to the end of the last whole record read (all of them when complete).
    pub whole_bytes: u64,
    /// The file does not end properly: where and why it stops (a record cut off, a record
    /// whose lengths cannot be right, a record that does not parse).
    pub cut: Option<String>,
    /// The cut is damage inside the file (a record that does not parse, a message on an
    /// unknown channel), not a file that merely ends early.
    pub damaged: bool,
}

/// A file that does not start with the MCAP magic.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
#[error("not an MCAP file (no MCAP magic at the start)")]
pub struct NotMcap;

/// One message, borrowed from the walker until its next step.
#[derive(Debug, Clone, Copy)]
pub struct Message<'a> {
    /// Channel id.
    pub channel: u16,
    /// Log time \[ns\].
    pub log_time: u64,
    /// Payload.
    pub data: &'a [u8],
}

/// Takes in a record: a schema, channel, metadata or attachment into `head`; a message is
/// returned as (channel, log time, payload length), an error if its channel is unknown.
pub(super) fn absorb(
    head: &mut Head,
    record: Record<'_>,
) -> Result<Option<(u16, u64, usize)>, String> {
    match record {
        Record::Schema { header, data } => {
            head.schemas.insert(
                header.id,
                SchemaRecord {
                    name: header.name,
                    encoding: header.encoding,
                    data: data.into_owned(),
                },
            );
        }
        Record::Channel(c) => {
            head.channels.insert(
                c.id,
                ChannelRecord {
                    topic: c.topic,
                    schema_id: c.schema_id,
                    message_encoding: c.message_encoding,
                },
            );
        }
        Record::Message { header, data } => {
            let id = header.channel_id;
            if !head.channels.contains_key(&id) {
                return Err(format!("a message on unknown channel {id}"));
            }
            return Ok(Some((id, header.log_time, data.len())));
        }
        Record::Metadata(m) => {
            head.metadata.insert(m.name, m.metadata);
        }
        Record::Attachment { header, data, .. } => {
            head.attachments
                .insert(header.name, (header.media_type, data.into_owned()));
        }
        _ => {}
    }
    Ok(None)
}
