//! Recordings of a trajectory in MCAP (viewable in Foxglove).
//!
//! JSON messages, each channel with a `jsonschema` schema, log_time = simulated time in ns.
//! Channels: `/state` (coordinates as deviations and absolute, velocities, RWM branch),
//! `/contact` (per contact: lambda, gap, mode), `/excitation` (F_e), `/events`, `/summary`.
//! `/contact` fields are prefixed by the contact's name (`rwm_lambda_n`, `niche_wall_gap_m`).
//! zstd chunks of `CHUNK_BYTES` of messages, each flushed to the file when finished, so a killed
//! process loses at most the chunk being written; [`inspect`] reads such a file back.
pub mod inspect;
pub mod mcap_writer;
pub use mcap_writer::McapRecorder;
