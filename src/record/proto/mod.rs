//! The protobuf encoding of the dense channels (MCAP's `protobuf` profile: each channel's
//! schema is a serialized `FileDescriptorSet`, named by its message's full name; each message
//! is that message's wire encoding).
//!
//! - `/state`, `/contact` and `/excitation` are flat messages of the package `rwsim`, their
//!   schemas built per recording from the model's fields ([`flat`]), their messages written
//!   directly in the wire format ([`wire`]).
//! - `/scene` is Foxglove's official `foxglove.SceneUpdate` ([`SCENE_UPDATE`]), written from
//!   the same frame as its JSON encoding ([`dynamic`]).
//! - `/events`, `/log` and `/summary` stay JSON: a few messages per run, read by people and
//!   by `jq`.

pub mod dynamic;
pub mod flat;
pub mod wire;

use prost_reflect::{DescriptorPool, MessageDescriptor};

/// The `FileDescriptorSet` of `foxglove.SceneUpdate` and the files it imports, compiled by
/// protoc from the `.proto` files that `@foxglove/schemas` 2.1.0 generates (see
/// `foxglove/README.md`).
pub const SCENE_UPDATE: &[u8] = include_bytes!("../foxglove/SceneUpdate.fds");

/// The descriptor of `foxglove.SceneUpdate`.
pub fn scene_update() -> MessageDescriptor {
    static POOL: std::sync::OnceLock<DescriptorPool> = std::sync::OnceLock::new();
    POOL.get_or_init(|| {
        DescriptorPool::decode(SCENE_UPDATE).expect("the vendored descriptor set decodes")
    })
    .get_message_by_name("foxglove.SceneUpdate")
    .expect("the vendored set declares foxglove.SceneUpdate")
}

/// How a recording's dense channels (`/state`, `/contact`, `/excitation`, `/scene`) are
/// encoded (`recording.encoding`).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub enum Encoding {
    /// Protobuf: 8 bytes per number, a third of JSON's bytes, and less to compress.
    #[default]
    Protobuf,
    /// JSON objects with JSON schemas, readable without a protobuf decoder.
    Json,
}
