//! The recordings in a real viewer: Lichtblick 1.28.1 (the open-source continuation of Foxglove
//! Studio) in headless Chromium, from `../shared/viewer/` (its README). Three recordings, each
//! with the layout docs/TIME_DOMAIN.md tells users to use, opened the way it tells them
//! (`?ds=remote-file&ds.url=...&layoutUrl=...`), driven by `tests/viewer/drive.js`:
//!
//! - the default lift-off run with its scene, played from the start (so that the Log panel
//!   receives the events as a user watching it would), `recordings/foxglove-layout.json`;
//! - a creep hold, `recordings/foxglove-layout-creep.json`, seeked to its end;
//! - a sound run (`scenarios/audio-speech.toml`), `recordings/foxglove-layout-sound.json`,
//!   seeked to its end; its chunks stored uncompressed (`recording.compression = "none"`), so
//!   the viewer reads both kinds of chunk.
//!
//! What fails it: a console line about the recording (a missing frame, schema or topic, a
//! decoding error, a page error); an alert other than "High frequency topics detected" (the
//! dense channels are written at the integration's sample rate, which Lichtblick calls high
//! above 60 Hz of log time); a 3D panel that shows a fill rather than the bodies; a Plot series
//! that does not span its panel or stays flat; fewer event lines in the Log panel than the run
//! has (at most 3 asked for); a State Transitions panel without both contact modes of a run
//! that lifts off. Lichtblick's parser (`parse/check-mcap.js`) must also decode every message
//! and resolve every path of the layout.
//!
//! One console line is a start-up transient of Lichtblick's 3D panel, not of the recording:
//! "[general > followTf] No coordinate frames found", written while the panel renders before
//! the first message has arrived. It is accepted only before the recording has loaded (the
//! summary shown), and the panel must then show the chain.
//!
//! Where `../shared/viewer` is absent (a user's clone) the test is skipped with the reason
//! printed. Where it is present but Chromium, node or `playwright-core` is missing, the skip
//! is listed by `./test`, and with `RWSIM_REQUIRE_VIEWER` set (`./test --strict`, CI) it fails.

mod pixels;

use pixels::{hex, hue_sectors, share_of, trace, Image};
use serde_json::{json, Value};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

/// What the test needs from the machine.
struct Tools {
    viewer: PathBuf,
    node: PathBuf,
    chromium: PathBuf,
    /// A `node_modules` folder holding `playwright-core`.
    node_modules: PathBuf,
}

/// The first of `candidates` that runs with `--version`.
fn runnable(candidates: &[PathBuf]) -> Option<PathBuf> {
    candidates.iter().find_map(|c| {
        Command::new(c)
            .arg("--version")
            .output()
            .ok()
            .filter(|o| o.status.success())
            .map(|_| c.clone())
    })
}

/// The tools, or None (the test skipped, saying why).
fn tools() -> Option<Tools> {
    use std::io::Write;
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let viewer = std::env::var_os("RWSIM_VIEWER_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| root.join("../shared/viewer"));
    if !viewer.join("lichtblick-web-1.28.1.tgz").is_file() {
        let _ = writeln!(
            std::io::stderr(),
            "SKIPPED viewer: {} holds no Lichtblick build (a clone without ../shared/viewer)",
            viewer.display()
        );
        return None;
    }
    let env_path = |k: &str| std::env::var_os(k).map(PathBuf::from);
    let node = runnable(&[env_path("RWSIM_NODE").unwrap_or_else(|| "node".into())]);
    let chromium = runnable(&[
        env_path("RWSIM_CHROMIUM").unwrap_or_else(|| "/usr/bin/chromium".into()),
        "chromium".into(),
    ]);
    let node_modules = env_path("RWSIM_VIEWER_NODE_MODULES")
        .unwrap_or_else(|| root.join("target/viewer/node_modules"));
    let mut missing = Vec::new();
    if node.is_none() {
        missing.push("node (Node.js 18 or newer)".to_string());
    }
    if chromium.is_none() {
        missing.push("chromium (apt-get install --no-install-recommends chromium)".into());
    }
    if !node_modules.join("playwright-core/package.json").is_file() {
        missing.push(format!(
            "playwright-core in {} (`./test` installs it with npm)",
            node_modules.display()
        ));
    }
    if missing.is_empty() {
        return Some(Tools {
            viewer,
            node: node.unwrap(),
            chromium: chromium.unwrap(),
            node_modules,
        });
    }
    crate::common::skipped(
        &format!("SKIPPED viewer: needs {}", missing.join(", ")),
        "RWSIM_REQUIRE_VIEWER",
    );
    None
}

/// The web app unpacked into `site` (kept between runs while the archive is the same).
fn unpack_site(viewer: &Path, site: &Path) {
    let tgz = viewer.join("lichtblick-web-1.28.1.tgz");
    let stamp = format!("{}", std::fs::metadata(&tgz).unwrap().len());
    let stamp_file = site.join(".unpacked-from");
    if std::fs::read_to_string(&stamp_file).is_ok_and(|s| s == stamp) {
        return;
    }
    let _ = std::fs::remove_dir_all(site);
    std::fs::create_dir_all(site).unwrap();
    let ok = Command::new("tar")
        .arg("xzf")
        .arg(&tgz)
        .arg("-C")
        .arg(site)
        .arg("--strip-components=1")
        .status()
        .expect("tar runs");
    assert!(ok.success(), "tar could not unpack {}", tgz.display());
    std::fs::write(stamp_file, stamp).unwrap();
}

/// `serve.py` on a free port, stopped when dropped.
struct Server {
    child: Child,
    port: u16,
}

impl Server {
    fn start(viewer: &Path, site: &Path) -> Server {
        let port = std::net::TcpListener::bind("127.0.0.1:0")
            .unwrap()
            .local_addr()
            .unwrap()
            .port();
        let child = Command::new("python3")
            .arg(viewer.join("serve.py"))
            .arg(site)
            .arg(port.to_string())
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .expect("python3 runs serve.py");
        let t0 = Instant::now();
        while std::net::TcpStream::connect(("127.0.0.1", port)).is_err() {
            assert!(
                t0.elapsed() < Duration::from_secs(20),
                "serve.py did not listen"
            );
            std::thread::sleep(Duration::from_millis(100));
        }
        Server { child, port }
    }
}

impl Drop for Server {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// One recording and what a person expects to see of it.
struct Case {
    name: &'static str,
    file: String,
    layout: &'static str,
    /// "play" from the start, or "seek" to the end.
    mode: &'static str,
    /// Contact modes the State Transitions panel shows.
    modes: usize,
}

/// An RFC 3339 time of `t_s` seconds after the epoch (the log times of a recording without a
/// start time), rounded down to the nanosecond.
fn rfc3339(t_s: f64) -> String {
    let ns = (t_s * 1e9).floor() as u64;
    let (s, ns) = (ns / 1_000_000_000, ns % 1_000_000_000);
    assert!(s < 86_400, "a recording longer than a day");
    format!(
        "1970-01-01T{:02}:{:02}:{:02}.{ns:09}Z",
        s / 3600,
        (s / 60) % 60,
        s % 60
    )
}

/// Records the three recordings into `site`; their cases.
fn record(site: &Path) -> Vec<Case> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    for l in [
        "foxglove-layout.json",
        "foxglove-layout-creep.json",
        "foxglove-layout-sound.json",
    ] {
        std::fs::copy(root.join("recordings").join(l), site.join(l)).unwrap();
    }
    let out = |n: &str| site.join(n).display().to_string();
    let scene = ["--set", "recording.scene=true"];
    for args in [
        vec!["run", "--out", &out("lift-off.mcap")],
        vec!["creep", "scenarios/creep.toml", "--out", &out("creep.mcap")],
        vec![
            "run",
            "scenarios/audio-speech.toml",
            "--set",
            "recording.compression=none",
            "--out",
            &out("sound.mcap"),
        ],
    ] {
        let all: Vec<&str> = args.iter().copied().chain(scene).collect();
        let (_, err, code) = crate::common::rwsim(&all);
        assert_eq!(code, Some(0), "rwsim {all:?}: {err}");
    }
    vec![
        Case {
            name: "lift-off",
            file: "lift-off.mcap".into(),
            layout: "foxglove-layout.json",
            mode: "play",
            modes: 2,
        },
        Case {
            name: "creep",
            file: "creep-c_su___10_n_m.mcap".into(),
            layout: "foxglove-layout-creep.json",
            mode: "seek",
            modes: 1,
        },
        Case {
            name: "sound",
            file: "sound.mcap".into(),
            layout: "foxglove-layout-sound.json",
            mode: "seek",
            modes: 1,
        },
    ]
}

/// `rwsim inspect --json` of a recording.
fn inspect(file: &Path) -> Value {
    let f = file.display().to_string();
    let (out, err, code) = crate::common::rwsim(&["inspect", "--json", &f]);
    assert_eq!(code, Some(0), "inspect {f}: {err}");
    serde_json::from_str(&out).unwrap()
}

/// Runs `node script args` with `NODE_PATH`, killed after `limit`; (stdout+stderr, success).
fn node(tools: &Tools, args: &[&std::ffi::OsStr], limit: Duration) -> (String, bool) {
    let mut child = Command::new(&tools.node)
        .args(args)
        .env("NODE_PATH", &tools.node_modules)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("node runs");
    let t0 = Instant::now();
    loop {
        if child.try_wait().unwrap().is_some() {
            break;
        }
        if t0.elapsed() > limit {
            let _ = child.kill();
            break;
        }
        std::thread::sleep(Duration::from_millis(200));
    }
    let out = child.wait_with_output().unwrap();
    let text = format!(
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    (text, out.status.success())
}

/// The console lines of a report that speak of a problem with the recording.
fn bad_console_lines(report: &Value) -> Vec<String> {
    let loaded = report["loaded_ms"].as_f64().unwrap_or(f64::INFINITY);
    let about_data = [
        "missing schema",
        "error in topic",
        "decod",
        "not found",
        "no coordinate frames",
        "failed to",
    ];
    report["console"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|l| {
            let (kind, text) = (l["type"].as_str().unwrap(), l["text"].as_str().unwrap());
            let lower = text.to_lowercase();
            // Lichtblick aborts its own range requests as it reads ahead: not a failure.
            if kind == "requestfailed" {
                return !text.contains("ERR_ABORTED");
            }
            // The 3D panel's start-up transient (see the module's doc).
            if lower.contains("no coordinate frames found") && l["ms"].as_f64().unwrap() < loaded {
                return false;
            }
            kind == "error" || kind == "pageerror" || about_data.iter().any(|p| lower.contains(p))
        })
        .map(|l| format!("{} ms [{}] {}", l["ms"], l["type"], l["text"]))
        .collect()
}

/// The checks of one recording's report; the problems found.
fn judge(case: &Case, report: &Value, out: &Path, layout: &Value, events: usize) -> Vec<String> {
    let mut problems = Vec::new();
    let name = case.name;
    if report["stage"] != "done" {
        problems.push(format!(
            "{name}: the viewer stopped at '{}': {} (see {name}-failed.png)",
            report["stage"], report["error"]
        ));
        return problems;
    }
    problems.extend(
        bad_console_lines(report)
            .into_iter()
            .map(|l| format!("{name}: console: {l}")),
    );
    // Alerts: only the documented one.
    let tab = report["alerts_tab"].as_str().unwrap_or("");
    let count: usize = tab
        .split_whitespace()
        .nth(1)
        .and_then(|n| n.parse().ok())
        .unwrap_or(0);
    let body = report["alerts_body"].as_str().unwrap_or("");
    let allowed = usize::from(body.contains("High frequency topics detected"));
    if count != allowed {
        problems.push(format!(
            "{name}: {count} alert(s), {allowed} of them the documented high-frequency one; the sidebar says:\n{}",
            body.lines().take(40).collect::<Vec<_>>().join("\n")
        ));
    }
    let panel = |id: &str| -> Option<Image> {
        let png = report["panels"][id]["png"].as_str()?;
        Some(Image::read(&out.join(png)))
    };
    // 3D: the bodies on the background, not a fill.
    match panel("3D!chain") {
        None => problems.push(format!("{name}: no 3D panel")),
        Some(img) => {
            let bg = share_of(&img, hex("#202028"), 8);
            let hues = hue_sectors(&img, 0.002);
            if !(0.4..0.97).contains(&bg) || hues.len() < 2 {
                problems.push(format!(
                    "{name}: the 3D panel is {:.0} % background with {} colour(s) (hue sectors {hues:?}): not the chain",
                    100.0 * bg,
                    hues.len()
                ));
            }
        }
    }
    // Plots: every series spans its panel and moves.
    // Lichtblick's first line colours (suite-base/src/util/plotColors.ts, toolsColorScheme).
    let palette = ["#4e98e2", "#f5774d", "#f7df71"];
    for (id, config) in layout["configById"].as_object().unwrap() {
        if !id.starts_with("Plot!") {
            continue;
        }
        let Some(img) = panel(id) else {
            problems.push(format!("{name}: no panel {id}"));
            continue;
        };
        for (k, path) in config["paths"].as_array().unwrap().iter().enumerate() {
            let Some(colour) = palette.get(k) else {
                problems.push(format!(
                    "{name}: {id} plots {} series; this test knows the colours of {}",
                    k + 1,
                    palette.len()
                ));
                break;
            };
            let t = trace(&img, hex(colour));
            if t.columns < 0.5 || t.spread_px < 5.0 {
                problems.push(format!(
                    "{name}: {id} draws {} flat or short: over {:.0} % of the columns, moving {} px",
                    path["value"],
                    100.0 * t.columns,
                    t.spread_px
                ));
            }
        }
    }
    // State Transitions: the contact modes the run went through, each its own colour. A run
    // that stays in contact shows one hue (so the panel adds none of its own); where the modes
    // alternate within a pixel their colours blend, so a run through two shows two or more.
    match panel("StateTransitions!mode") {
        None => problems.push(format!("{name}: no State Transitions panel")),
        Some(img) => {
            let hues = hue_sectors(&img, 0.0005);
            let shown = if case.modes == 1 {
                hues.len() == 1
            } else {
                hues.len() >= case.modes
            };
            if !shown {
                problems.push(format!(
                    "{name}: the State Transitions panel shows {} colour(s) (hue sectors {hues:?}), the run went through {} mode(s)",
                    hues.len(),
                    case.modes
                ));
            }
        }
    }
    // Log: the events' lines.
    let lines = report["log_lines"].as_array().map_or(0, Vec::len);
    if lines < events.min(3) {
        problems.push(format!(
            "{name}: the Log panel shows {lines} event line(s) of {events}"
        ));
    }
    problems
}

#[test]
fn the_recordings_show_in_lichtblick_as_the_docs_say() {
    let Some(tools) = tools() else { return };
    let work = Path::new(env!("CARGO_TARGET_TMPDIR")).join("viewer");
    let site = work.join("site");
    unpack_site(&tools.viewer, &site);
    let out = work.join("out");
    let _ = std::fs::remove_dir_all(&out);
    std::fs::create_dir_all(&out).unwrap();
    let cases = record(&site);

    // Lichtblick's own parser: every channel, every message, every layout path.
    let check = tools.viewer.join("parse/check-mcap.js");
    for c in &cases {
        let (text, ok) = node(
            &tools,
            &[
                check.as_os_str(),
                site.join(&c.file).as_os_str(),
                site.join(c.layout).as_os_str(),
            ],
            Duration::from_secs(120),
        );
        assert!(ok, "check-mcap.js {} {}:\n{text}", c.file, c.layout);
    }

    let server = Server::start(&tools.viewer, &site);
    let base = format!("http://127.0.0.1:{}", server.port);
    let inspected: Vec<Value> = cases.iter().map(|c| inspect(&site.join(&c.file))).collect();
    let plan = json!({
        "base": base,
        "chromium": tools.chromium,
        "recordings": cases.iter().zip(&inspected).map(|(c, i)| json!({
            "name": c.name,
            "file": c.file,
            "layout": c.layout,
            "mode": c.mode,
            "end_time": rfc3339(i["t_range_s"][1].as_f64().unwrap()),
            "timeout_ms": 120_000,
        })).collect::<Vec<_>>(),
    });
    let plan_file = work.join("plan.json");
    std::fs::write(&plan_file, serde_json::to_vec_pretty(&plan).unwrap()).unwrap();
    let drive = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/viewer/drive.js");
    let (text, _) = node(
        &tools,
        &[drive.as_os_str(), plan_file.as_os_str(), out.as_os_str()],
        Duration::from_secs(600),
    );
    drop(server);

    let mut problems = Vec::new();
    for (c, i) in cases.iter().zip(&inspected) {
        let Ok(bytes) = std::fs::read(out.join(format!("{}.json", c.name))) else {
            problems.push(format!("{}: the driver wrote no report:\n{text}", c.name));
            continue;
        };
        let report: Value = serde_json::from_slice(&bytes).unwrap();
        let layout: Value =
            serde_json::from_slice(&std::fs::read(site.join(c.layout)).unwrap()).unwrap();
        let events = i["events"].as_array().map_or(0, Vec::len);
        problems.extend(judge(c, &report, &out, &layout, events));
    }
    assert!(
        problems.is_empty(),
        "in Lichtblick (screenshots and reports in {}):\n{}",
        out.display(),
        problems.join("\n")
    );
}
