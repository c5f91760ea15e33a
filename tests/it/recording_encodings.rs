//! The two encodings of a recording (issue 23, part 3): a run recorded as protobuf reads back
//! as exactly the messages of the same run recorded as JSON, every number to the last bit
//! (JSON prints each double so that it reads back as itself), with the same names, times and
//! sequence; the protobuf channels carry descriptor sets that declare what their messages
//! hold; and a damaged protobuf message is reported, never read as numbers.

use crate::common;

use common::rwsim;
use rwsim::record::decode::Decoder;
use rwsim::record::read::contents;
use serde_json::Value;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

fn dir() -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR")).join("encodings");
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Per topic: (schema name, schema encoding, message encoding), and the messages as
/// (log_time, decoded) in file order.
type Read = BTreeMap<String, ((String, String, String), Vec<(u64, Value)>)>;

fn read(path: &Path) -> Read {
    let bytes = std::fs::read(path).unwrap();
    let (c, stopped) = contents(&bytes, |_| true);
    assert!(stopped.is_none(), "{stopped:?}");
    let d = Decoder::new(&c.schemas, &c.channels);
    let mut out = Read::new();
    for (id, m) in &c.messages {
        let ch = &c.channels[id];
        let s = &c.schemas[&ch.schema_id];
        let e = out.entry(m.topic.clone()).or_insert_with(|| {
            (
                (
                    s.name.clone(),
                    s.encoding.clone(),
                    ch.message_encoding.clone(),
                ),
                Vec::new(),
            )
        });
        e.1.push((m.log_time, d.json(*id, &m.data).unwrap()));
    }
    out
}

/// Records `scenario` (None: the default case) with `sets` in both encodings.
fn both(name: &str, scenario: Option<&str>, sets: &[&str]) -> (Read, Read, [u64; 2]) {
    let mut out = Vec::new();
    for encoding in ["protobuf", "json"] {
        let file = dir().join(format!("{name}-{encoding}.mcap"));
        let mut args: Vec<String> = vec!["run".into()];
        if let Some(s) = scenario {
            args.push(common::scenario_path(s).display().to_string());
        }
        for s in sets
            .iter()
            .copied()
            .chain([format!("recording.encoding={encoding}").as_str()])
        {
            args.extend(["--set".to_string(), s.to_string()]);
        }
        args.extend(["--out".into(), file.display().to_string()]);
        let a: Vec<&str> = args.iter().map(String::as_str).collect();
        let (_, err, code) = rwsim(&a);
        assert_eq!(code, Some(0), "{err}");
        out.push((read(&file), std::fs::metadata(&file).unwrap().len()));
    }
    let (j, jb) = out.pop().unwrap();
    let (p, pb) = out.pop().unwrap();
    (p, j, [pb, jb])
}

fn agree(p: &Read, j: &Read) {
    assert_eq!(
        p.keys().collect::<Vec<_>>(),
        j.keys().collect::<Vec<_>>(),
        "the same channels"
    );
    for (topic, ((name, schema_enc, msg_enc), messages)) in p {
        let ((jname, jschema_enc, jmsg_enc), jmessages) = &j[topic];
        assert_eq!(name, jname, "{topic}");
        assert_eq!(
            (jschema_enc.as_str(), jmsg_enc.as_str()),
            ("jsonschema", "json")
        );
        let dense =
            ["/state", "/contact", "/excitation", "/display", "/scene"].contains(&topic.as_str());
        let expected = if dense {
            ("protobuf", "protobuf")
        } else {
            ("jsonschema", "json")
        };
        assert_eq!((schema_enc.as_str(), msg_enc.as_str()), expected, "{topic}");
        assert_eq!(messages.len(), jmessages.len(), "{topic}");
        for ((t, m), (jt, jm)) in messages.iter().zip(jmessages) {
            assert_eq!(t, jt, "{topic}");
            if topic == "/summary" {
                // It names its own file.
                let strip = |v: &Value| {
                    let mut v = v.clone();
                    v.as_object_mut().unwrap().remove("recording");
                    v
                };
                assert_eq!(strip(m), strip(jm));
            } else {
                assert_eq!(m, jm, "{topic} at {t} ns");
            }
        }
    }
}

#[test]
fn a_protobuf_recording_reads_back_as_the_json_recording_of_the_same_run() {
    let (p, j, [pb, jb]) = both("default", None, &[]);
    agree(&p, &j);
    // Each number to the bit, compared as f64 (serde_json's equality of numbers).
    let first = &p["/state"].1[1].1;
    assert!(first["u_h_m"].as_f64().unwrap() != 0.0, "{first}");
    assert!(pb < jb, "protobuf {pb} bytes, JSON {jb}");
}

#[test]
fn both_encodings_agree_with_two_contacts_and_the_scene() {
    let (p, j, _) = both(
        "hammering",
        Some("hammering.toml"),
        &["recording.scene=true", "recording.scene_rate_hz=2000"],
    );
    agree(&p, &j);
    let contact = &p["/contact"].1.last().unwrap().1;
    for k in [
        "rwm_mode",
        "niche_wall_mode",
        "niche_wall_gap_m",
        "niche_wall_in_contact",
    ] {
        assert!(contact.get(k).is_some(), "{k}: {contact}");
    }
    assert!(p["/scene"].1.len() > 10);
}

/// The descriptor sets name each message's fields with the JSON schema's names and describe
/// them with their units.
#[test]
fn the_descriptors_declare_the_fields_of_the_json_schemas() {
    let file = dir().join("declared.mcap");
    let (_, err, code) = rwsim(&["run", "--out", file.to_str().unwrap()]);
    assert_eq!(code, Some(0), "{err}");
    let bytes = std::fs::read(&file).unwrap();
    let (c, _) = contents(&bytes, |_| true);
    // The JSON encoding's schemas of the same run, by name: their properties.
    let json_file = dir().join("declared-json.mcap");
    let (_, err, code) = rwsim(&[
        "run",
        "--set",
        "recording.encoding=json",
        "--out",
        json_file.to_str().unwrap(),
    ]);
    assert_eq!(code, Some(0), "{err}");
    let json_bytes = std::fs::read(&json_file).unwrap();
    let (jc, _) = contents(&json_bytes, |_| true);
    let properties: BTreeMap<String, Vec<String>> = jc
        .schemas
        .values()
        .map(|s| {
            let v: Value = serde_json::from_slice(&s.data).unwrap();
            let mut keys: Vec<String> = v["properties"]
                .as_object()
                .unwrap()
                .keys()
                .cloned()
                .collect();
            keys.sort();
            (s.name.clone(), keys)
        })
        .collect();
    let mut seen = 0;
    for s in c.schemas.values().filter(|s| s.encoding == "protobuf") {
        let set =
            <prost_types::FileDescriptorSet as prost::Message>::decode(s.data.as_slice()).unwrap();
        let file = &set.file[0];
        let message = &file.message_type[0];
        assert_eq!(format!("rwsim.{}", message.name()), s.name);
        let comments: Vec<&str> = file.source_code_info.as_ref().unwrap().location[1..]
            .iter()
            .map(|l| l.leading_comments())
            .collect();
        assert_eq!(comments.len(), message.field.len());
        let mut names: Vec<String> = message.field.iter().map(|f| f.name().to_string()).collect();
        names.sort();
        assert_eq!(
            names, properties[&s.name],
            "{}: the JSON schema's fields",
            s.name
        );
        for (f, comment) in message.field.iter().zip(comments) {
            // Every number has its unit in brackets; a mode names its values.
            assert!(
                comment.contains('[')
                    || comment.contains("contact (closed)")
                    || comment.starts_with(" 1 while"),
                "{}.{}: {comment}",
                s.name,
                f.name()
            );
        }
        seen += 1;
    }
    assert_eq!(seen, 3, "/state, /contact and /excitation");
}

/// A protobuf message cut short is an error of the reader that names it.
#[test]
fn a_damaged_protobuf_message_is_an_error() {
    let schema = rwsim::record::proto::flat::FlatSchema {
        name: "Excitation",
        description: "x".into(),
        fields: vec![rwsim::record::proto::flat::Field {
            name: "t_s".into(),
            number: 1,
            kind: rwsim::record::proto::flat::Kind::Double,
            description: "t [s]".into(),
        }],
    };
    let d = Decoder::of_schema(
        "rwsim.Excitation",
        "protobuf",
        &schema.descriptor_set(),
        "protobuf",
    );
    let mut b = Vec::new();
    rwsim::record::proto::wire::double(&mut b, 1, 0.25);
    assert_eq!(d.json(0, &b).unwrap(), serde_json::json!({"t_s": 0.25}));
    let e = d.json(0, &b[..5]).unwrap_err().to_string();
    assert!(e.contains("rwsim.Excitation"), "{e}");
    let e = Decoder::of_schema(
        "rwsim.Other",
        "protobuf",
        &schema.descriptor_set(),
        "protobuf",
    )
    .json(0, &b)
    .unwrap_err()
    .to_string();
    assert!(e.contains("does not declare rwsim.Other"), "{e}");
}
