//! Writes the synthetic sounds of `samples/sounds/` (issue 13), all 16-bit mono PCM WAV at
//! 22.05 kHz, labelled as synthetic in their INFO comment:
//!
//! - `speech-shaped.wav`: 4 s of noise with the long-term average speech spectrum of ANSI
//!   S3.5-1997, Table 3 (normal vocal effort), RMS 0.1 of full scale;
//! - `tones-chord.wav`: 250 Hz - 4 kHz tones, then a C major chord (3 s);
//! - `clicks-drum.wav`: a click train, then two drum-like hits (1 s).
//!
//! Run from the repository's root: `cargo run --release --example make_sounds`. The
//! generators are in `rwsim::audio::synth` (seeded, so the files are reproducible).

use rwsim::audio::{synth, wav};
use std::path::Path;

fn main() -> std::io::Result<()> {
    let fs = 22_050.0;
    let dir = Path::new("samples/sounds");
    std::fs::create_dir_all(dir)?;
    let sounds = [
        (
            "speech-shaped.wav",
            "speech-shaped noise",
            synth::speech_shaped_noise(fs, 4.0, 0.1, 2024),
            "synthetic: Gaussian noise shaped to the long-term average speech spectrum of ANSI S3.5-1997 Table 3 (normal vocal effort, 160 Hz - 8 kHz), RMS 0.1 of full scale, seed 2024; made by rwsim examples/make_sounds.rs",
        ),
        (
            "tones-chord.wav",
            "tones and a chord",
            synth::tones_and_chord(fs),
            "synthetic: tones at 250, 500, 1000, 2000, 4000 Hz (0.4 s each, peak 0.5, 10 ms ramps), then a C major chord C4 E4 G4 C5 (1 s, peak 0.5); made by rwsim examples/make_sounds.rs",
        ),
        (
            "clicks-drum.wav",
            "clicks and a drum",
            synth::clicks_and_drum(fs, 7),
            "synthetic: five single-sample clicks 100 ms apart, then two drum-like hits (120 Hz damped 40 ms, with a noise burst damped 8 ms); made by rwsim examples/make_sounds.rs",
        ),
    ];
    for (file, title, x, comment) in sounds {
        let path = dir.join(file);
        wav::write_pcm16(&path, fs as u32, &x, title, comment)?;
        println!("{} ({} samples)", path.display(), x.len());
    }
    Ok(())
}
