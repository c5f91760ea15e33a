//! Recordings of a trajectory in MCAP (viewable in Foxglove).
//!
//! JSON messages, each channel with a `jsonschema` schema, log_time = simulated time in ns.
//! Channels: `/state` (coordinates as deviations and absolute, velocities, RWM branch),
//! `/contact` (per contact: lambda, gap, mode), `/excitation` (F_e), `/events`, `/summary`.
//! zstd chunks of at most `CHUNK_BYTES`, so a killed process loses at most about one chunk.
pub mod mcap_writer;
pub use mcap_writer::McapRecorder;
