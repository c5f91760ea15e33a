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

/// The messages of `bytes` in file order, for which `wanted(topic)` holds, and the error that
/// stopped the reading early, if any. `ignore_end_magic` reads a truncated file.
pub fn messages(
    bytes: &[u8],
    ignore_end_magic: bool,
    wanted: impl Fn(&str) -> bool,
) -> (Vec<Message>, Option<String>) {
    let limit = RECORD_LIMIT_BYTES.max(bytes.len());
    let mut reader = LinearReader::new_with_options(
        LinearReaderOptions::default()
            .with_record_length_limit(limit)
            .with_skip_end_magic(ignore_end_magic),
    );
    let mut schemas: BTreeMap<u16, String> = BTreeMap::new();
    let mut channels: BTreeMap<u16, (String, u16)> = BTreeMap::new();
    let mut out = Vec::new();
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
            Ok(Record::Schema { header, .. }) => {
                schemas.insert(header.id, header.name);
            }
            Ok(Record::Channel(c)) => {
                channels.insert(c.id, (c.topic, c.schema_id));
            }
            Ok(Record::Message { header, data }) => {
                let Some((topic, schema_id)) = channels.get(&header.channel_id) else {
                    return (
                        out,
                        Some(format!(
                            "a message on unknown channel {}",
                            header.channel_id
                        )),
                    );
                };
                if wanted(topic) {
                    out.push(Message {
                        topic: topic.clone(),
                        schema: schemas.get(schema_id).cloned().unwrap_or_default(),
                        log_time: header.log_time,
                        data: data.into_owned(),
                    });
                }
            }
            Ok(_) => {}
            Err(e) => return (out, Some(e.to_string())),
        }
    }
    (out, None)
}
