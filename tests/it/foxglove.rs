//! What Foxglove is shown: each shipped layout (`recordings/foxglove-layout*.json`) names only
//! panels that it lays out and message paths that exist in a recording of its job with
//! `/scene`; `/display` is the SI channels scaled to the units the plots label; `/scene`
//! carries Foxglove's official schema and draws the chain where the state says, in a frame that
//! `/tf` declares; the start-time
//! key moves log_time and every stamp with it, and `inspect` still reports simulated time.

use crate::common;

use common::rwsim;
use serde_json::Value;
use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

fn dir() -> std::path::PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR")).join("foxglove");
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Per topic: schema name, schema (its encoding and data), messages (log_time, decoded).
type Topics = BTreeMap<String, (String, (String, Vec<u8>), Vec<(u64, Value)>)>;

/// The top-level fields a channel's schema declares: a JSON schema's properties, or the
/// fields of the protobuf message its descriptor set names.
fn declared(name: &str, (encoding, data): &(String, Vec<u8>)) -> BTreeSet<String> {
    match encoding.as_str() {
        "jsonschema" => {
            let v: Value = serde_json::from_slice(data).unwrap();
            v["properties"]
                .as_object()
                .unwrap()
                .keys()
                .cloned()
                .collect()
        }
        "protobuf" => prost_reflect::DescriptorPool::decode(data.as_slice())
            .unwrap()
            .get_message_by_name(name)
            .unwrap()
            .fields()
            .map(|f| f.name().to_string())
            .collect(),
        other => panic!("schema encoding {other}"),
    }
}

fn read(path: &Path) -> Topics {
    let bytes = std::fs::read(path).unwrap();
    let mut out = Topics::new();
    for m in mcap::MessageStream::new(&bytes).unwrap() {
        let m = m.unwrap();
        let s = m
            .channel
            .schema
            .as_ref()
            .expect("every channel has a schema");
        let e = out.entry(m.channel.topic.clone()).or_insert_with(|| {
            (
                s.name.clone(),
                (s.encoding.clone(), s.data.to_vec()),
                Vec::new(),
            )
        });
        e.2.push((m.log_time, common::decoded(&m)));
    }
    out
}

/// Runs the default case with `sets` (each a `--set` argument) into `name` and reads it back.
fn record(name: &str, sets: &[&str]) -> (std::path::PathBuf, Topics) {
    record_job(&["run"], name, sets)
}

/// Runs `job` (a subcommand and its scenario) with `sets` into `name` and reads it back (the
/// last case's file when the job writes one per case).
fn record_job(job: &[&str], name: &str, sets: &[&str]) -> (std::path::PathBuf, Topics) {
    let mut out = dir().join(name);
    let mut args: Vec<String> = job.iter().map(|s| s.to_string()).collect();
    for s in sets {
        args.extend(["--set".to_string(), s.to_string()]);
    }
    args.extend(["--out".to_string(), out.to_str().unwrap().to_string()]);
    let a: Vec<&str> = args.iter().map(String::as_str).collect();
    let (_, err, code) = rwsim(&a);
    assert_eq!(code, Some(0), "{err}");
    if !out.exists() {
        // One file per case: `<stem>-<label>.mcap`; the last of them.
        let stem = name.trim_end_matches(".mcap");
        let mut cases: Vec<_> = std::fs::read_dir(dir())
            .unwrap()
            .map(|e| e.unwrap().path())
            .filter(|p| {
                p.file_name()
                    .unwrap()
                    .to_string_lossy()
                    .starts_with(&format!("{stem}-"))
            })
            .collect();
        cases.sort();
        out = cases
            .pop()
            .unwrap_or_else(|| panic!("{job:?} wrote no {name}"));
    }
    let topics = read(&out);
    (out, topics)
}

fn leaves(v: &Value, out: &mut BTreeSet<String>) {
    match v {
        Value::String(s) => {
            out.insert(s.clone());
        }
        Value::Object(m) => {
            leaves(&m["first"], out);
            leaves(&m["second"], out);
        }
        _ => panic!("a layout node is a panel id or a split: {v}"),
    }
}

/// The shipped layouts and the job each is for (docs/TIME_DOMAIN.md).
const LAYOUTS: [(&str, &[&str]); 3] = [
    ("foxglove-layout.json", &["run"]),
    (
        "foxglove-layout-sound.json",
        &["run", "scenarios/audio-speech.toml"],
    ),
    (
        "foxglove-layout-creep.json",
        &["creep", "scenarios/creep.toml"],
    ),
];

#[test]
fn the_shipped_layouts_show_only_what_a_recording_of_their_job_has() {
    for (file, job) in LAYOUTS {
        let layout: Value = serde_json::from_str(
            &std::fs::read_to_string(
                Path::new(env!("CARGO_MANIFEST_DIR"))
                    .join("recordings")
                    .join(file),
            )
            .unwrap(),
        )
        .unwrap();
        let (_, topics) = record_job(
            job,
            &format!("layout-{file}.mcap"),
            &["recording.scene=true"],
        );
        layout_shows(&layout, &topics);
    }
}

/// Every panel of `layout` is laid out and configured, and names what `topics` have.
fn layout_shows(layout: &Value, topics: &Topics) {
    let config = layout["configById"].as_object().unwrap();
    let mut laid_out = BTreeSet::new();
    leaves(&layout["layout"], &mut laid_out);
    let configured: BTreeSet<String> = config.keys().cloned().collect();
    assert_eq!(laid_out, configured, "every panel laid out is configured");
    let field_of = |path: &str| {
        let (topic, field) = path.split_once('.').expect("/topic.field");
        let (name, schema, messages) = topics
            .get(topic)
            .unwrap_or_else(|| panic!("{path}: no topic {topic}"));
        assert!(
            declared(name, schema).contains(field),
            "{path}: {field} not in the schema of {topic}"
        );
        assert!(
            messages.iter().all(|(_, m)| m.get(field).is_some()),
            "{path}: a message without {field}"
        );
    };
    let mut kinds = BTreeSet::new();
    for (id, c) in config {
        let kind = id.split('!').next().unwrap();
        kinds.insert(kind.to_string());
        match kind {
            "Plot" | "StateTransitions" => {
                for p in c["paths"].as_array().unwrap() {
                    field_of(p["value"].as_str().unwrap());
                }
            }
            "RosOut" => {
                let t = c["topicToRender"].as_str().unwrap();
                assert_eq!(topics[t].0, "foxglove.Log");
            }
            "3D" => {
                for t in c["topics"].as_object().unwrap().keys() {
                    assert_eq!(topics[t].0, "foxglove.SceneUpdate");
                }
                three_d_frames(c, topics);
            }
            "RawMessages" => {
                assert!(topics.contains_key(c["topicPath"].as_str().unwrap()));
            }
            _ => panic!("{id}: a panel this test does not know"),
        }
    }
    // What the issue asks for: plots, the mode's transitions, the Log panel and the 3D panel.
    for k in ["Plot", "StateTransitions", "RosOut", "3D"] {
        assert!(kinds.contains(k), "the layout has no {k} panel");
    }
}

/// The 3D panel's frames: every `/scene` frame's entities are drawn in a frame that a
/// `foxglove.FrameTransform` on `/tf` declares at the same log time (a viewer that seeks finds
/// it there; without one Lichtblick reported "No coordinate frames found" and "Frame rwsim not
/// found"); a frame the panel follows is one of them; and the axes of every declared frame are
/// hidden (drawn at their default size they filled 90 % of the panel around the millimetre
/// chain).
fn three_d_frames(c: &Value, topics: &Topics) {
    let (name, _, transforms) = &topics["/tf"];
    assert_eq!(name, "foxglove.FrameTransform");
    let mut declared: BTreeMap<u64, BTreeSet<String>> = BTreeMap::new();
    let mut frames = BTreeSet::new();
    for (t, m) in transforms {
        let child = m["child_frame_id"].as_str().unwrap().to_string();
        frames.insert(child.clone());
        frames.insert(m["parent_frame_id"].as_str().unwrap().to_string());
        declared.entry(*t).or_default().insert(child);
    }
    let (_, _, scenes) = &topics["/scene"];
    assert!(!scenes.is_empty());
    for (t, m) in scenes {
        for e in m["entities"].as_array().unwrap() {
            let f = e["frame_id"].as_str().unwrap();
            assert!(
                declared.get(t).is_some_and(|d| d.contains(f)),
                "/scene at {t} ns draws in `{f}`, which no /tf message at that time declares"
            );
        }
    }
    if let Some(f) = c.get("followTf").and_then(Value::as_str) {
        assert!(frames.contains(f), "followTf `{f}` is not a declared frame");
    }
    for f in &frames {
        assert_eq!(
            c["transforms"][format!("frame:{f}")]["visible"],
            false,
            "the axes of frame `{f}` are drawn"
        );
    }
}

/// `/display` is `/contact`, `/excitation` and `/state` at the same log time, in µN and nm.
#[test]
fn the_display_channel_is_the_si_channels_in_micronewtons_and_nanometres() {
    let (_, topics) = record("display.mcap", &["recording.scene=true"]);
    let by_time = |topic: &str| -> BTreeMap<u64, &Value> {
        topics[topic].2.iter().map(|(t, v)| (*t, v)).collect()
    };
    let (contact, excitation, state) = (
        by_time("/contact"),
        by_time("/excitation"),
        by_time("/state"),
    );
    let display = &topics["/display"].2;
    assert_eq!(
        display.len(),
        topics["/state"].2.len(),
        "one with every sample"
    );
    let pairs = [
        ("rwm_lambda_un", &contact, "rwm_lambda_n", 1e6),
        ("rwm_gap_nm", &contact, "rwm_gap_m", 1e9),
        ("fe_un", &excitation, "fe_n", 1e6),
        ("y_s_nm", &state, "y_s_m", 1e9),
        ("y_cf_nm", &state, "y_cf_m", 1e9),
        ("y_h_nm", &state, "y_h_m", 1e9),
    ];
    let mut moved = BTreeSet::new();
    for (t, d) in display {
        for (field, source, si, factor) in pairs {
            // protobuf leaves a 0 out; the decoded message has it as absent.
            let got = d.get(field).and_then(Value::as_f64).unwrap_or(0.0);
            let want = source[t].get(si).and_then(Value::as_f64).unwrap_or(0.0) * factor;
            assert!(
                (got - want).abs() <= 1e-12 * want.abs().max(1.0),
                "{field} at {t} ns: {got} vs {si} x {factor} = {want}"
            );
            if got.abs() > 1.0 {
                moved.insert(field);
            }
        }
    }
    // Every plotted value is more than one unit somewhere: none draws flat on a 0..0.001 axis.
    assert_eq!(moved.len(), pairs.len(), "{moved:?}");
}

#[test]
fn the_scene_draws_the_chain_from_the_state_with_the_official_schema() {
    let (_, topics) = record(
        "scene.mcap",
        &[
            "recording.scene=true",
            "recording.scene_exaggeration=2000",
            "recording.scene_rate_hz=5000",
        ],
    );
    let vendored = |file: &str| {
        std::fs::read(
            Path::new(env!("CARGO_MANIFEST_DIR"))
                .join("src/record/foxglove")
                .join(file),
        )
        .unwrap()
    };
    let (name, schema, frames) = &topics["/scene"];
    assert_eq!(name, "foxglove.SceneUpdate");
    assert_eq!(
        schema,
        &("protobuf".to_string(), vendored("SceneUpdate.fds")),
        "the official descriptor set, as vendored"
    );
    // The JSON encoding: Foxglove's official JSON schema, and the same frames.
    let (_, json) = record(
        "scene-json.mcap",
        &[
            "recording.scene=true",
            "recording.scene_exaggeration=2000",
            "recording.scene_rate_hz=5000",
            "recording.encoding=json",
        ],
    );
    let (json_name, json_schema, json_frames) = &json["/scene"];
    assert_eq!(json_name, "foxglove.SceneUpdate");
    assert_eq!(
        json_schema,
        &("jsonschema".to_string(), vendored("SceneUpdate.json"))
    );
    assert_eq!(json_frames, frames, "both encodings carry the same frames");
    // 5 kHz over 0.12 s: 601 frames on the grid (every 200 us from 0), plus one at each
    // event time.
    let grid = frames.iter().filter(|(t, _)| t % 200_000 == 0).count();
    assert_eq!(grid, 601, "grid frames");
    let event_times: BTreeSet<u64> = topics["/events"].2.iter().map(|(t, _)| *t).collect();
    let expected: BTreeSet<u64> = (0..=600u64)
        .map(|k| k * 200_000)
        .chain(event_times)
        .collect();
    let times: BTreeSet<u64> = frames.iter().map(|(t, _)| *t).collect();
    assert_eq!(times, expected, "frames on the grid and at the events");
    // The housing's cube moves by 2000 u_h from its place; u_h from /state at the same time.
    let states: BTreeMap<u64, &Value> = topics["/state"].2.iter().map(|(t, v)| (*t, v)).collect();
    let mut checked = 0;
    for (t, f) in frames.iter().step_by(50) {
        let e = &f["entities"][0];
        assert_eq!(e["frame_id"], "rwsim");
        let u_h = states[t]["u_h_m"].as_f64().unwrap();
        let x = e["cubes"][4]["pose"]["position"]["x"].as_f64().unwrap();
        // Face at 0.05 mm, half the 2.3 mm housing behind it.
        let expected = 0.05e-3 + 2000.0 * u_h + 1.15e-3;
        assert!((x - expected).abs() < 1e-12, "{x} vs {expected}");
        let mode = &topics["/contact"]
            .2
            .iter()
            .find(|(tc, _)| tc == t)
            .unwrap()
            .1["rwm_mode"];
        let g = e["spheres"][1]["color"]["g"].as_f64().unwrap();
        assert_eq!(
            g > 0.5,
            mode == "contact",
            "the contact's colour is its mode"
        );
        checked += 1;
    }
    assert!(checked > 10);
}

#[test]
fn a_start_time_moves_every_stamp_and_inspect_keeps_simulated_time() {
    let start: u64 = 1_765_800_000;
    let (out, topics) = record(
        "start.mcap",
        &[
            &format!("recording.start_time_unix_s={start}"),
            "recording.scene=true",
        ],
    );
    let start_ns = start * 1_000_000_000;
    for (topic, (_, _, messages)) in &topics {
        for (t, m) in messages {
            assert!(*t >= start_ns, "{topic}");
            if let Some(ts) = m.get("t_s").and_then(Value::as_f64) {
                let sim = (*t - start_ns) as f64 / 1e9;
                assert!((sim - ts).abs() < 1e-9, "{topic}: {sim} vs {ts}");
            }
            // foxglove.Log and foxglove.SceneUpdate carry their own stamps: log_time.
            let stamp = m
                .get("timestamp")
                .or_else(|| m.pointer("/entities/0/timestamp"));
            if let Some(s) = stamp {
                let ns = s["sec"].as_u64().unwrap() * 1_000_000_000 + s["nsec"].as_u64().unwrap();
                assert_eq!(ns, *t, "{topic}");
            }
        }
    }
    let i = rwsim::record::inspect::inspect("start", &std::fs::read(&out).unwrap()).unwrap();
    assert_eq!(i.metadata["start_time_unix_s"], start.to_string());
    assert!(
        (i.t_range_s.unwrap()[1] - 0.12).abs() < 1e-9,
        "{:?}",
        i.t_range_s
    );
}
