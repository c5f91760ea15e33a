//! A recording's chunks stored uncompressed (`recording.compression = "none"`, issue 35): the
//! same message records, byte for byte, as the zstd recording of the same run, read by the
//! mcap crate's own reader (CRCs checked); every chunk stored as written; `rwsim verify`
//! reruns it; and a file cut inside a chunk (a killed run) gives back every chunk before the
//! cut.

use crate::common;
use common::rwsim;
use std::path::{Path, PathBuf};

fn dir(compression: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join("compression")
        .join(compression);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Records hammering (both contacts) with the scene into `name`, its chunks stored with
/// `compression`.
pub fn record(compression: &str, name: &str) -> PathBuf {
    let file = dir(compression).join(name);
    let compression = format!("recording.compression={compression}");
    common::record_hammering(&file, &["recording.scene_rate_hz=2000", &compression]);
    file
}

/// A message record: topic, sequence, log and publish time \[ns\], data.
type Record = (String, u32, u64, u64, Vec<u8>);

/// The message records of the whole chunks of `bytes` up to `upto`, in file order;
/// `/summary`'s data without its `recording` (the file it names).
fn records(bytes: &[u8], upto: usize) -> Vec<Record> {
    let opts = mcap::read::Options::IgnoreEndMagic.into();
    let mut v = Vec::new();
    for m in mcap::MessageStream::new_with_options(&bytes[..upto], opts).unwrap() {
        let Ok(m) = m else { break };
        let mut data = m.data.to_vec();
        if m.channel.topic == "/summary" {
            let mut s: serde_json::Value = serde_json::from_slice(&data).unwrap();
            s.as_object_mut().unwrap().remove("recording");
            data = serde_json::to_vec(&s).unwrap();
        }
        let (seq, log, publish) = (m.sequence, m.log_time, m.publish_time);
        v.push((m.channel.topic.clone(), seq, log, publish, data));
    }
    v
}

#[test]
fn an_uncompressed_recording_holds_the_records_of_the_zstd_one() {
    let (zstd, none) = (record("zstd", "same.mcap"), record("none", "same.mcap"));
    let (z, n) = (std::fs::read(&zstd).unwrap(), std::fs::read(&none).unwrap());
    let (zr, nr) = (records(&z, z.len()), records(&n, n.len()));
    for topic in [
        "/state",
        "/contact",
        "/excitation",
        "/scene",
        "/events",
        "/summary",
    ] {
        assert!(zr.iter().any(|r| r.0 == topic), "{topic}");
    }
    assert_eq!(zr.len(), nr.len());
    assert!(
        zr == nr,
        "the uncompressed file's records differ from the zstd file's"
    );
    for (bytes, name, compressed) in [(&z, "zstd", true), (&n, "", false)] {
        let s = mcap::Summary::read(bytes).unwrap().expect("a summary");
        assert!(s.chunk_indexes.len() > 5);
        for ci in &s.chunk_indexes {
            assert_eq!(ci.compression, name);
            assert_eq!(
                ci.compressed_size < ci.uncompressed_size,
                compressed,
                "{ci:?}"
            );
        }
    }
    // The same run: 2.0-2.3 times the bytes uncompressed, measured.
    assert!(n.len() > z.len() * 3 / 2, "{} against {}", n.len(), z.len());
    let (text, err, code) = rwsim(&["verify", none.to_str().unwrap()]);
    assert_eq!(code, Some(0), "{text}{err}");
}

/// A killed uncompressed run: the file cut inside a chunk gives back, through `rwsim
/// inspect`, exactly the messages of the chunks written whole before the cut.
#[test]
fn an_uncompressed_file_cut_inside_a_chunk_gives_back_the_chunks_before_it() {
    let none = record("none", "to-cut.mcap");
    let bytes = std::fs::read(&none).unwrap();
    let s = mcap::Summary::read(&bytes).unwrap().expect("a summary");
    let chunk = &s.chunk_indexes[s.chunk_indexes.len() / 2];
    let cut = (chunk.chunk_start_offset + chunk.chunk_length / 2) as usize;
    let whole: usize = s
        .chunk_indexes
        .iter()
        .filter(|c| c.chunk_start_offset < chunk.chunk_start_offset)
        .map(|c| {
            s.read_message_indexes(&bytes, c)
                .unwrap()
                .values()
                .map(Vec::len)
                .sum::<usize>()
        })
        .sum();
    assert!(whole > 1000, "{whole}");
    let cut_file = dir("none").join("cut.mcap");
    std::fs::write(&cut_file, &bytes[..cut]).unwrap();
    let (stdout, err, code) = rwsim(&["inspect", "--json", cut_file.to_str().unwrap()]);
    assert_eq!(code, Some(0), "{err}");
    let i: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    assert_eq!(i["complete"], false, "{i}");
    assert_eq!(i["message_count"].as_u64().unwrap() as usize, whole, "{i}");
    let recovered = i["recovered_bytes"].as_u64().unwrap() as usize;
    let got = records(&bytes, recovered);
    assert_eq!(got.len(), whole);
    assert!(got[..] == records(&bytes, bytes.len())[..whole]);
}
