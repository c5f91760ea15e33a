//! Regression of lift-off detection against the reference recordings in `recordings/`: each is
//! rerun with the arguments `recordings/references.txt` gives, and its events (kind, contact,
//! time, velocities) are compared event by event with the stored ones.

mod common;
use common::rwsim;
use rwsim::record::inspect::inspect;
use std::path::Path;

#[test]
fn events_match_the_reference_recordings() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let list = std::fs::read_to_string(root.join("recordings/references.txt")).unwrap();
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("regression");
    std::fs::create_dir_all(&dir).unwrap();
    let mut checked = 0;
    for line in list
        .lines()
        .filter(|l| !l.starts_with('#') && !l.trim().is_empty())
    {
        let mut words = line.split_whitespace();
        let name = words.next().unwrap();
        let args: Vec<&str> = words.collect();
        let out = dir.join(name);
        let run_args = [&args[..], &["--out", out.to_str().unwrap()]].concat();
        let (_, err, code) = rwsim(&run_args);
        assert_eq!(code, Some(0), "{name}: {err}");
        let reference = root.join("recordings").join(name);
        let want = inspect(name, &std::fs::read(&reference).unwrap()).unwrap();
        let got = inspect(name, &std::fs::read(&out).unwrap()).unwrap();
        assert!(want.complete && got.complete);
        assert_eq!(
            got.events.len(),
            want.events.len(),
            "{name}: number of events"
        );
        assert!(
            want.events.len() > 30,
            "{name}: a reference with few events"
        );
        for (g, w) in got.events.iter().zip(&want.events) {
            assert_eq!(g["kind"], w["kind"], "{name}: {g} vs {w}");
            assert_eq!(g["contact"], w["contact"], "{name}: {g} vs {w}");
            let (tg, tw) = (g["t_s"].as_f64().unwrap(), w["t_s"].as_f64().unwrap());
            assert!(
                (tg - tw).abs() < 1e-9,
                "{name}: event at {tg} s, reference {tw} s"
            );
            for key in ["velocities_before_m_per_s", "velocities_after_m_per_s"] {
                for (a, b) in g[key]
                    .as_array()
                    .unwrap()
                    .iter()
                    .zip(w[key].as_array().unwrap())
                {
                    let (a, b) = (a.as_f64().unwrap(), b.as_f64().unwrap());
                    // Velocities at located events, to the integrator's global accuracy.
                    assert!(
                        (a - b).abs() <= 1e-5 * b.abs() + 1e-8,
                        "{name}: {key} {a} vs {b} at {tw} s"
                    );
                }
            }
        }
        checked += 1;
    }
    assert_eq!(checked, 3);
}
