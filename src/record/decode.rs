//! A recorded message as the JSON object it stands for, whatever its encoding: a `json`
//! message is parsed; a `protobuf` one is decoded through its channel's descriptor set
//! ([`super::proto::dynamic`]), its fields under their proto names. Both encodings of one run
//! read back as the same objects.

use super::read::{Contents, SchemaRecord};
use prost_reflect::{DescriptorPool, MessageDescriptor};
use serde_json::Value;
use std::collections::BTreeMap;

/// How one schema's messages are read.
#[derive(Debug, Clone)]
enum Codec {
    Json,
    Protobuf(MessageDescriptor),
    /// The schema cannot be read (why).
    Broken(String),
}

fn codec(schema: &SchemaRecord, message_encoding: &str) -> Codec {
    match (schema.encoding.as_str(), message_encoding) {
        ("protobuf", "protobuf") => match DescriptorPool::decode(schema.data.as_slice()) {
            Ok(pool) => match pool.get_message_by_name(&schema.name) {
                Some(d) => Codec::Protobuf(d),
                None => Codec::Broken(format!(
                    "its descriptor set does not declare {}",
                    schema.name
                )),
            },
            Err(e) => Codec::Broken(format!("its descriptor set does not decode: {e}")),
        },
        (_, "json") => Codec::Json,
        (s, m) => Codec::Broken(format!(
            "schema encoding \"{s}\" with message encoding \"{m}\" is not one rwsim reads"
        )),
    }
}

fn decode(codec: &Codec, data: &[u8]) -> Result<Value, String> {
    match codec {
        Codec::Json => serde_json::from_slice(data).map_err(|e| format!("not JSON: {e}")),
        Codec::Protobuf(d) => super::proto::dynamic::to_json(d, data),
        Codec::Broken(why) => Err(why.clone()),
    }
}

/// The decoders of the channels of one file, by channel id.
#[derive(Debug, Clone, Default)]
pub struct Decoder {
    channels: BTreeMap<u16, Codec>,
}

impl Decoder {
    /// The decoders of `contents`' channels.
    pub fn new(contents: &Contents) -> Self {
        let channels = contents
            .channels
            .iter()
            .map(|(id, c)| {
                let codec = match contents.schemas.get(&c.schema_id) {
                    Some(s) => codec(s, &c.message_encoding),
                    None if c.message_encoding == "json" => Codec::Json,
                    None => Codec::Broken(format!("channel {} has no schema", c.topic)),
                };
                (*id, codec)
            })
            .collect();
        Self { channels }
    }

    /// The message `data` of channel `channel_id` as a JSON value.
    pub fn json(&self, channel_id: u16, data: &[u8]) -> Result<Value, String> {
        match self.channels.get(&channel_id) {
            Some(c) => decode(c, data),
            None => Err(format!("a message on unknown channel {channel_id}")),
        }
    }

    /// The decoder of one channel (read as channel 0) from its schema's name, encoding and
    /// data and its message encoding: for readers that hand a schema with each message, such
    /// as the mcap crate's.
    pub fn of_schema(name: &str, encoding: &str, schema: &[u8], message_encoding: &str) -> Self {
        let s = SchemaRecord {
            name: name.into(),
            encoding: encoding.into(),
            data: schema.to_vec(),
        };
        Self {
            channels: BTreeMap::from([(0, codec(&s, message_encoding))]),
        }
    }
}
