//! The messages of an MCAP recording held in memory, for a small file or a test: a
//! [`super::walk::Walker`] collected. Readers of files that may be large stream through the
//! walker instead.

use std::collections::BTreeMap;

pub use super::walk::RECORD_LIMIT_BYTES;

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

/// Everything a file holds: schemas and channels by id, and the messages with their
/// channel id.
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

/// The messages of `bytes` in file order for which `wanted(topic)` holds, with the schemas,
/// channels, metadata and attachments, and where and why the reading stopped before the
/// file's end, if it did (`None` for a complete file; CRC failures are in
/// [`Contents::crc_failures`]).
pub fn contents(bytes: &[u8], wanted: impl Fn(&str) -> bool) -> (Contents, Option<String>) {
    let mut w = match super::walk::Walker::new(bytes, bytes.len() as u64) {
        Ok(w) => w,
        Err(e) => return (Contents::default(), Some(e.to_string())),
    };
    let mut messages = Vec::new();
    while let Some((m, head)) = w.next() {
        let topic = head.topic(m.channel);
        if wanted(topic) {
            let message = Message {
                topic: topic.to_string(),
                schema: head.schema_name(m.channel).to_string(),
                log_time: m.log_time,
                data: m.data.to_vec(),
            };
            messages.push((m.channel, message));
        }
    }
    let (h, end) = w.finish();
    let c = Contents {
        schemas: h.schemas,
        channels: h.channels,
        messages,
        metadata: h.metadata,
        attachments: h.attachments,
        crc_failures: h.crc_failures,
    };
    (c, end.cut)
}
