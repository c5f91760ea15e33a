//! Reading the messages of an MCAP file with every length bounded. The mcap crate's message
//! stream allocates whatever a record inside a chunk claims to hold, so one damaged length
//! field aborts the process (a 2.4e18-byte allocation); this reader runs the crate's sans-io
//! reader with a record length limit instead, so a damaged file ends in an error that says
//! where, after everything before it was read.

use mcap::records::Record;
use mcap::sans_io::linear_reader::{LinearReadEvent, LinearReader, LinearReaderOptions};
use std::collections::BTreeMap;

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
    /// Encoding ("jsonschema").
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
    /// Message encoding ("json").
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
}

/// The messages of `bytes` in file order, for which `wanted(topic)` holds, and the error that
/// stopped the reading early, if any. `ignore_end_magic` reads a truncated file.
pub fn messages(
    bytes: &[u8],
    ignore_end_magic: bool,
    wanted: impl Fn(&str) -> bool,
) -> (Vec<Message>, Option<String>) {
    let (c, stopped) = contents(bytes, ignore_end_magic, wanted);
    (c.messages.into_iter().map(|(_, m)| m).collect(), stopped)
}

/// [`messages`] with the schemas, channels, metadata and attachments they came with, in one
/// pass over the file.
pub fn contents(
    bytes: &[u8],
    ignore_end_magic: bool,
    wanted: impl Fn(&str) -> bool,
) -> (Contents, Option<String>) {
    let limit = RECORD_LIMIT_BYTES.max(bytes.len());
    let mut reader = LinearReader::new_with_options(
        LinearReaderOptions::default()
            .with_record_length_limit(limit)
            .with_skip_end_magic(ignore_end_magic),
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
