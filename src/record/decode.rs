//! A recorded message as the JSON object it stands for, whatever its encoding: a `json`
//! message is parsed; a `protobuf` one is decoded through its channel's descriptor set
//! ([`super::proto::dynamic`]), its fields under their proto names. Both encodings of one run
//! read back as the same objects.

use super::read::{ChannelRecord, SchemaRecord};
use prost_reflect::{DescriptorPool, MessageDescriptor};
use serde_json::Value;
use std::collections::BTreeMap;

/// Why a message does not read as JSON.
#[derive(Debug, thiserror::Error)]
pub enum DecodeError {
    /// A `json` message that is not JSON.
    #[error("not JSON: {0}")]
    NotJson(#[source] serde_json::Error),
    /// A `protobuf` message that is not one of its schema's message.
    #[error("not a valid {message} message: {source}")]
    NotProtobuf {
        /// The message's full name.
        message: String,
        /// What the protobuf decoder found.
        #[source]
        source: prost::DecodeError,
    },
    /// Its channel's schema is not read (why).
    #[error("{0}")]
    Schema(String),
    /// No channel has its id.
    #[error("a message on unknown channel {0}")]
    UnknownChannel(u16),
}

/// How one schema's messages are read.
#[derive(Debug, Clone)]
enum Codec {
    Json,
    Protobuf(MessageDescriptor),
    /// The schema cannot be read (why).
    Broken(String),
}

/// The largest descriptor set read \[bytes\]: 1 MiB (rwsim's largest, Foxglove's
/// `SceneUpdate`, is 5.5 kB; a 24 MB one took 20 s and 590 MB to load).
pub const MAX_DESCRIPTOR_SET_BYTES: usize = 1 << 20;

/// The most fields a message of a schema may expand to with every nested message present
/// ([`expanded_fields`]): a decoded message holds every field, also one not sent, so a schema
/// of two-field messages nested 40 deep would make 2^40 of them.
pub const MAX_EXPANDED_FIELDS: usize = 10_000;

/// Why the schema `m` is not read: it contains itself (directly or through other messages), or
/// its messages expand to more than [`MAX_EXPANDED_FIELDS`] fields.
fn shape_problem(m: &MessageDescriptor) -> Option<String> {
    let mut sizes = BTreeMap::new();
    match expanded_fields(m, &mut Vec::new(), &mut sizes) {
        Err(Shape::Recursive(path)) => Some(format!(
            "its message {} contains itself ({}): recursive schemas are not read",
            m.full_name(),
            path.join(" -> ")
        )),
        Err(Shape::TooLarge) => Some(format!(
            "its message {} expands to more than {MAX_EXPANDED_FIELDS} fields (nested messages): such schemas are not read",
            m.full_name()
        )),
        Ok(_) => None,
    }
}

/// What [`expanded_fields`] refused.
enum Shape {
    /// A cycle, as the messages on it.
    Recursive(Vec<String>),
    /// Past [`MAX_EXPANDED_FIELDS`].
    TooLarge,
}

/// The fields of `m` with every message-typed field expanded, N(m) = sum over its fields f of
/// (1 + N(type of f)) for a singular message field, else 1 (a list is empty when not sent, and
/// its elements are bounded by the message's bytes); each message type counted once
/// (`sizes`), a cycle on `path` refused.
fn expanded_fields(
    m: &MessageDescriptor,
    path: &mut Vec<String>,
    sizes: &mut BTreeMap<String, usize>,
) -> Result<usize, Shape> {
    let name = m.full_name().to_string();
    if let Some(n) = sizes.get(&name) {
        return Ok(*n);
    }
    if let Some(at) = path.iter().position(|p| *p == name) {
        let mut cycle = path[at..].to_vec();
        cycle.push(name);
        return Err(Shape::Recursive(cycle));
    }
    path.push(name.clone());
    let mut n = 0usize;
    for f in m.fields() {
        n += 1;
        if let prost_reflect::Kind::Message(inner) = f.kind() {
            // A list of messages is checked for cycles too: its elements can nest as deep as
            // the bytes allow.
            let inner_n = expanded_fields(&inner, path, sizes)?;
            if !f.is_list() && !f.is_map() {
                n += inner_n;
            }
        }
        if n > MAX_EXPANDED_FIELDS {
            return Err(Shape::TooLarge);
        }
    }
    path.pop();
    sizes.insert(name, n);
    Ok(n)
}

/// The descriptor pool of a schema's serialized `FileDescriptorSet`, or why there is none.
/// prost-reflect 0.16.5 panics (an index out of bounds while it labels the error) on a file
/// whose `syntax` is neither "proto2" nor "proto3", which a damaged or foreign recording can
/// hold: the set is decoded once, such a set refused before the pool is built from it, and a
/// panic of the builder on anything else caught and refused too. (Built from the decoded set,
/// the pool drops the files' extension options, which no message reading uses.)
fn pool_of(data: &[u8]) -> Result<DescriptorPool, String> {
    let undecodable =
        |e: &dyn std::fmt::Display| format!("its descriptor set does not decode: {e}");
    let set = <prost_types::FileDescriptorSet as prost::Message>::decode(data)
        .map_err(|e| undecodable(&e))?;
    if let Some(syntax) = set
        .file
        .iter()
        .filter_map(|f| f.syntax.as_deref())
        .find(|s| !matches!(*s, "proto2" | "proto3"))
    {
        let shown: String = syntax.chars().take(40).collect();
        return Err(format!(
            "its descriptor set declares the syntax {shown:?}; rwsim reads proto2 and proto3"
        ));
    }
    match std::panic::catch_unwind(move || DescriptorPool::from_file_descriptor_set(set)) {
        Ok(built) => built.map_err(|e| undecodable(&e)),
        Err(_) => Err("its descriptor set could not be built (the protobuf library failed)".into()),
    }
}

fn codec(schema: &SchemaRecord, message_encoding: &str) -> Codec {
    match (schema.encoding.as_str(), message_encoding) {
        ("protobuf", "protobuf") if schema.data.len() > MAX_DESCRIPTOR_SET_BYTES => {
            Codec::Broken(format!(
                "its descriptor set is {} bytes; at most {MAX_DESCRIPTOR_SET_BYTES} are read",
                schema.data.len()
            ))
        }
        ("protobuf", "protobuf") => match pool_of(&schema.data) {
            Ok(pool) => match pool.get_message_by_name(&schema.name) {
                Some(d) => match shape_problem(&d) {
                    Some(why) => Codec::Broken(why),
                    None => Codec::Protobuf(d),
                },
                None => Codec::Broken(format!(
                    "its descriptor set does not declare {}",
                    schema.name
                )),
            },
            Err(why) => Codec::Broken(why),
        },
        (_, "json") => Codec::Json,
        (s, m) => Codec::Broken(format!(
            "schema encoding \"{s}\" with message encoding \"{m}\" is not one rwsim reads"
        )),
    }
}

fn decode(codec: &Codec, data: &[u8]) -> Result<Value, DecodeError> {
    match codec {
        Codec::Json => serde_json::from_slice(data).map_err(DecodeError::NotJson),
        Codec::Protobuf(d) => {
            super::proto::dynamic::to_json(d, data).map_err(|source| DecodeError::NotProtobuf {
                message: d.full_name().to_string(),
                source,
            })
        }
        Codec::Broken(why) => Err(DecodeError::Schema(why.clone())),
    }
}

/// The decoders of the channels of one file, by channel id.
#[derive(Debug, Clone, Default)]
pub struct Decoder {
    channels: BTreeMap<u16, Codec>,
    /// Each channel's topic, for [`Decoder::refused`].
    topics: BTreeMap<u16, String>,
}

impl Decoder {
    /// The decoders of the `channels` of a file with its `schemas`.
    pub fn new(
        schemas: &BTreeMap<u16, SchemaRecord>,
        channels: &BTreeMap<u16, ChannelRecord>,
    ) -> Self {
        let mut d = Self::default();
        for (id, c) in channels {
            d.add(*id, c, schemas.get(&c.schema_id));
        }
        d
    }

    /// The decoder of channel `id`, `c`, with its schema (if it has one).
    fn add(&mut self, id: u16, c: &ChannelRecord, schema: Option<&SchemaRecord>) {
        let codec = match schema {
            Some(s) => codec(s, &c.message_encoding),
            None if c.message_encoding == "json" => Codec::Json,
            None => Codec::Broken(format!("channel {} has no schema", c.topic)),
        };
        self.channels.insert(id, codec);
        self.topics.insert(id, c.topic.clone());
    }

    /// [`Decoder::json`] during a walk: a channel's decoder is made from `head` when its first
    /// message comes.
    pub fn json_streamed(
        &mut self,
        head: &super::walk::Head,
        channel_id: u16,
        data: &[u8],
    ) -> Result<Value, DecodeError> {
        if !self.channels.contains_key(&channel_id) {
            if let Some(c) = head.channels.get(&channel_id) {
                self.add(channel_id, c, head.schemas.get(&c.schema_id));
            }
        }
        self.json(channel_id, data)
    }

    /// The channels among `topics` whose schema is not read (too large, recursive, not
    /// decodable: bad input), each as "channel TOPIC: why".
    pub fn refused(&self, topics: &[&str]) -> Vec<String> {
        self.channels
            .iter()
            .filter_map(|(id, c)| match (c, self.topics.get(id)) {
                (Codec::Broken(why), Some(t)) if topics.contains(&t.as_str()) => {
                    Some(format!("channel {t}: {why}"))
                }
                _ => None,
            })
            .collect()
    }

    /// The message `data` of channel `channel_id` as a JSON value.
    pub fn json(&self, channel_id: u16, data: &[u8]) -> Result<Value, DecodeError> {
        match self.channels.get(&channel_id) {
            Some(c) => decode(c, data),
            None => Err(DecodeError::UnknownChannel(channel_id)),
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
            topics: BTreeMap::new(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::record::proto::flat::{Field, FlatSchema, Kind};

    fn schema(data: Vec<u8>) -> SchemaRecord {
        SchemaRecord {
            name: "rwsim.Excitation".into(),
            encoding: "protobuf".into(),
            data,
        }
    }

    fn descriptor_set() -> Vec<u8> {
        let f = |name: &str, number| Field {
            name: name.into(),
            number,
            kind: Kind::Double,
            description: String::new(),
        };
        FlatSchema {
            name: "Excitation",
            description: String::new(),
            fields: vec![f("t_s", 1), f("f_e_n", 2)],
        }
        .descriptor_set()
    }

    /// A descriptor set whose file declares a syntax other than proto2 or proto3 (a byte of
    /// "proto3" changed, as a fuzzed recording had it) is refused with the reason: it made
    /// prost-reflect panic, and `rwsim diff` with it.
    #[test]
    fn an_unknown_syntax_is_refused_not_a_panic() {
        assert!(matches!(
            codec(&schema(descriptor_set()), "protobuf"),
            Codec::Protobuf(_)
        ));
        let mut set: prost_types::FileDescriptorSet =
            prost::Message::decode(descriptor_set().as_slice()).unwrap();
        set.file[0].syntax = Some("proto#".into());
        let data = prost::Message::encode_to_vec(&set);
        // What the library does with it (when this fails, prost-reflect is fixed and the
        // syntax check of `pool_of` can go).
        assert!(std::panic::catch_unwind(|| DescriptorPool::decode(data.as_slice())).is_err());
        match codec(&schema(data), "protobuf") {
            Codec::Broken(why) => assert!(why.contains("\"proto#\""), "{why}"),
            other => panic!("{other:?}"),
        }
    }
}
