//! The integration tests, in one test crate so that the library is linked into one test
//! binary, not into one per file (a new user's first `./test` spent most of its time linking
//! about 40). One module per area; helpers in `common`. Run one area with
//! `cargo test --release --test it fuzz::` (a module's name and `::`).

mod common;

mod audio;
mod bad_input;
mod calibrate;
mod cli_check;
mod cli_creep;
mod cli_figures;
mod cli_freq;
mod cli_inspect;
mod cli_liftoff;
mod cli_run;
mod creep;
mod damaged_recordings;
mod design;
mod distortion;
mod docs;
mod excitations;
mod explicit_core;
mod fit_kelvin;
mod foxglove;
mod fuzz;
mod impact_benchmark;
mod layers;
mod linear_consistency;
mod measured_ears;
mod method_choice;
mod new_user;
mod onset;
mod paper_frequency_domain;
mod population;
mod properties;
mod python_reader;
mod reconstruct;
mod recording_compression;
mod recording_encodings;
mod regression;
mod reliability;
mod samples;
mod signals;
mod transient;
mod untrusted;
mod verify;
mod viewer;
