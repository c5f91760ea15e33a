//! The protobuf encoding of the dense channels (MCAP's well-known `protobuf` schema and
//! message encoding; the file's header names no profile): each channel's schema is a
//! serialized `FileDescriptorSet`, named by its message's full name; each message is that
//! message's wire encoding.
//!
//! - `/state`, `/contact` and `/excitation` are flat messages of the package `rwsim`, their
//!   schemas built per recording from the model's fields ([`flat`]), their messages written
//!   directly in the wire format ([`wire`]).
//! - `/scene` is Foxglove's official `foxglove.SceneUpdate`, encoded by the Foxglove SDK
//!   ([`super::scene`]).
//! - [`dynamic`] reads any recording's protobuf back through its own descriptor set.
//! - `/events`, `/log` and `/summary` stay JSON: a few messages per run, read by people and
//!   by `jq`.

pub mod dynamic;
pub mod flat;
pub mod wire;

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
