//! Observers that put a trajectory somewhere for people and other programs: the MCAP
//! recording (viewable in Foxglove, [`McapRecorder`]), its reader ([`inspect`]), and the
//! progress bar on the terminal ([`progress`]).
//!
//! The dense channels are protobuf (each with its `FileDescriptorSet`, [`proto`]) or, with
//! `recording.encoding = "json"`, JSON with a `jsonschema`; `/events`, `/log` and `/summary`
//! are JSON in both. [`decode`] reads either back as the same JSON objects. log_time =
//! simulated time in ns.
//! Channels: `/state` (coordinates as deviations and absolute, velocities, RWM branch),
//! `/contact` (per contact: lambda, gap, mode), `/excitation` (F_e), `/events`, `/summary`.
//! `/contact` fields are prefixed by the contact's name (`rwm_lambda_n`, `niche_wall_gap_m`).
//! zstd chunks of `CHUNK_BYTES` of messages, each assembled in memory, compressed in one call
//! and flushed to the file when finished ([`mcap_file`]), so a killed process loses at most the
//! chunk being written; [`inspect`] reads such a file back.
pub mod columns;
mod committed;
pub mod compare;
pub mod decode;
pub mod dense;
pub mod display;
mod encoder;
pub mod inspect;
pub mod log;
pub mod mcap_file;
pub mod mcap_writer;
mod open;
pub mod progress;
pub mod proto;
pub mod read;
pub mod recover;
pub mod scene;
pub mod schema;
pub mod summary;
pub mod tf;
pub mod walk;
pub use mcap_file::Compression;
pub use mcap_writer::{Attachment, McapRecorder, RecordOptions, SceneOptions};
pub use proto::Encoding;
