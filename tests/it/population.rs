//! `rwsim population`: with every spread zero each sample is the base scenario's `rwsim freq`;
//! the same seed gives the same report; a sample the model cannot carry is counted and listed
//! with its values; bad tables are refused with the key named.

use crate::common;
use common::rwsim;
use serde_json::Value;
use std::path::Path;

fn dir() -> std::path::PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR")).join("population");
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn write(name: &str, text: &str) -> String {
    let p = dir().join(name);
    std::fs::write(&p, text).unwrap();
    p.to_str().unwrap().to_string()
}

const BASE: &str = "configuration = \"implanted\"\npreload_n = 2e-3\n[frequencies]\npoints = 80\n";

fn json(args: &[&str]) -> Value {
    let (out, err, code) = rwsim(args);
    assert_eq!(code, Some(0), "{args:?}: {err}");
    serde_json::from_str(&out).unwrap()
}

#[test]
fn with_zero_spreads_every_sample_is_the_base_scenarios_freq() {
    zero_spreads_give_freq("zero", BASE, 300.0);
}

#[test]
fn with_the_same_ear_yardstick_every_sample_is_freq_with_it() {
    // A stiffer TM, each ear against its own forward response: the population's L_eq,max
    // equals freq's with the same yardstick.
    let base = format!("analysis.l_eq_reference = \"same_ear\"\near.c_tm_n_per_m = 900\n{BASE}");
    zero_spreads_give_freq("same-ear", &base, 900.0);
}

/// A population of `base` whose spreads are zero (the preload 2 mN, the TM at `c_tm`) gives
/// every sample the results of `rwsim freq` of `base`.
fn zero_spreads_give_freq(name: &str, base_text: &str, c_tm: f64) {
    let pop = write(
        &format!("{name}.toml"),
        &format!(
            "{base_text}[population]\nsamples = 8\nfrequencies_hz = [700, 3000]\n\
             [[population.vary]]\nkey = \"preload_n\"\ndistribution = \"normal\"\nmean = 2e-3\nsd = 0\n\
             [[population.vary]]\nkey = \"ear.c_tm_n_per_m\"\ndistribution = \"uniform\"\nlow = {c_tm}\nhigh = {c_tm}\n"
        ),
    );
    let r = json(&["population", &pop, "--json"]);
    let base = write(&format!("{name}-base.toml"), base_text);
    let f = json(&["freq", &base, "--json"]);
    let at = json(&[
        "freq",
        &base,
        "--json",
        "--set",
        "frequencies.list_hz=[700, 3000]",
    ]);
    let c = &f["cases"][0];
    let a = &at["cases"][0];
    let want = [
        c["resonances_hz"][0].as_f64().unwrap(),
        c["l_eq_max_min_db"]["value"].as_f64().unwrap(),
        c["l_eq_max_min_db"]["freq_hz"].as_f64().unwrap(),
        c["equilibrium"]["rwm_share"].as_f64().unwrap(),
        a["l_eq_max_db"][0].as_f64().unwrap(),
        a["fe_ad_n"][0].as_f64().unwrap(),
        a["l_eq_max_db"][1].as_f64().unwrap(),
        a["fe_ad_n"][1].as_f64().unwrap(),
    ];
    let rows = r["sample_rows"].as_array().unwrap();
    assert_eq!(rows.len(), 8);
    for s in rows {
        let got: Vec<f64> = s["results"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_f64().unwrap())
            .collect();
        for (g, w) in got.iter().zip(want) {
            assert!((g / w - 1.0).abs() < 1e-12, "{g} vs {w}");
        }
    }
    // Every percentile is that value, and the indices of a constant are 0.
    for st in r["statistics"].as_array().unwrap() {
        let p: Vec<f64> = st["percentiles"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_f64().unwrap())
            .collect();
        assert!(
            p.windows(2)
                .all(|w| (w[0] - w[1]).abs() <= 1e-12 * w[0].abs()),
            "{st}"
        );
    }
    for s in r["sensitivities"].as_array().unwrap() {
        assert_eq!(s["total"]["value"], 0.0, "{s}");
    }
    assert_eq!(r["evaluated"], 8 * 4, "N (d + 2) ears with sensitivities");
}

#[test]
fn the_shipped_population_is_reproducible_and_writes_its_rows_and_plot() {
    let csv = dir().join("rows.csv");
    let svg = dir().join("pop.svg");
    let args = [
        "population",
        "scenarios/population.toml",
        "--json",
        "--set",
        "population.samples=64",
        "--csv",
        csv.to_str().unwrap(),
        "--plot",
        svg.to_str().unwrap(),
    ];
    let a = json(&args);
    let b = json(&args);
    assert_eq!(a, b, "the same seed gives the same report");
    let c = json(&[
        "population",
        "scenarios/population.toml",
        "--json",
        "--set",
        "population.samples=64",
        "--set",
        "population.seed=7",
    ]);
    assert_ne!(
        a["statistics"], c["statistics"],
        "another seed, other samples"
    );
    assert_eq!(a["failed"], 0);
    // The preload dominates the minimum of L_eq,max (F_e,ad = F_p / |G_F|, Eq. 24).
    let s: Vec<&Value> = a["sensitivities"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|s| s["result"] == "l_eq_max_min_db")
        .collect();
    let top = s
        .iter()
        .max_by(|x, y| {
            x["total"]["value"]
                .as_f64()
                .unwrap()
                .total_cmp(&y["total"]["value"].as_f64().unwrap())
        })
        .unwrap();
    assert_eq!(top["key"], "preload_n");
    let text = std::fs::read_to_string(&csv).unwrap();
    let mut lines = text.lines();
    let head: Vec<&str> = lines.next().unwrap().split(',').collect();
    assert_eq!(
        head.len(),
        1 + 5 + a["results"].as_array().unwrap().len() + 1
    );
    assert_eq!(lines.count(), 64);
    assert!(std::fs::read_to_string(&svg)
        .unwrap()
        .contains("Sobol indices"));
    assert!(dir().join("pop.png").exists());
}

#[test]
fn a_sample_the_model_cannot_carry_is_counted_and_listed_with_its_values() {
    // A normal mass around 1e-5 kg with sd 1e-5 draws negative masses, which the key's range
    // refuses: those samples fail, the others are analysed.
    let pop = write(
        "failing.toml",
        &format!(
            "{BASE}[population]\nsamples = 32\nsensitivities = false\n\
             [[population.vary]]\nkey = \"ear.m_mi_kg\"\ndistribution = \"normal\"\nmean = 1e-5\nsd = 1e-5\n"
        ),
    );
    let (out, err, code) = rwsim(&["population", &pop, "--json"]);
    assert_eq!(code, Some(0), "{err}");
    let r: Value = serde_json::from_str(&out).unwrap();
    let failed = r["failed"].as_u64().unwrap();
    assert!(failed > 0 && failed < 32, "{failed}");
    assert!(err.contains("could not be analysed"), "{err}");
    let bad: Vec<&Value> = r["sample_rows"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|s| s.get("error").is_some())
        .collect();
    assert_eq!(bad.len() as u64, failed);
    for s in bad {
        assert!(s["values"][0].as_f64().unwrap() <= 0.0, "{s}");
        assert!(s["error"].as_str().unwrap().contains("ear.m_mi_kg"), "{s}");
    }
}

#[test]
fn bad_population_tables_are_refused_naming_the_key() {
    for (body, fragment) in [
        ("[[population.vary]]\nkey = \"preload_n\"\ndistribution = \"gamma\"\n", "population.vary[0].distribution"),
        ("[[population.vary]]\nkey = \"preload_n\"\ndistribution = \"normal\"\nmean = 1e-3\n", "bad.toml:5:1: key `population.vary[0].sd` = (missing): must be given: distribution = \"normal\" needs `sd`"),
        ("[population]\nsamples = 4\n", "no keys to vary"),
        (
            "[[population.vary]]\nkey = \"rwm.fit_degree\"\ndistribution = \"uniform\"\nlow = 1\nhigh = 3\n",
            "bad.toml:6:1: key `population.vary[0].key` = \"rwm.fit_degree\": must be a scenario key that takes one real number: `rwm.fit_degree` is of type integer",
        ),
        (
            "[[population.vary]]\nkey = \"ear.no_such_key\"\ndistribution = \"uniform\"\nlow = 1\nhigh = 3\n",
            "`ear.no_such_key` is not a scenario key",
        ),
        (
            "[population]\nsampler = \"sobol\"\nsamples = 100000\n[[population.vary]]\nkey = \"preload_n\"\ndistribution = \"uniform\"\nlow = 1e-3\nhigh = 2e-3\n",
            "at most 65536",
        ),
        (
            "[[population.vary]]\nkey = \"preload_n\"\ndistribution = \"uniform\"\nlow = 1e-3\nhigh = 2e-3\n[[population.correlations]]\na = \"preload_n\"\nb = \"ear.m_s_kg\"\nrank = 0.5\n",
            "`ear.m_s_kg` is not a varied key",
        ),
    ] {
        let p = write("bad.toml", &format!("{BASE}{body}"));
        let (out, err, code) = rwsim(&["population", &p]);
        assert_eq!(code, Some(2), "{body}: {err}");
        assert!(out.is_empty());
        assert!(err.contains(fragment), "{body}: {err}");
        assert!(err.contains("bad.toml"), "{err}");
    }
}

#[test]
fn shards_merged_give_the_report_of_a_single_run() {
    let base = [
        "population",
        "scenarios/population.toml",
        "--set",
        "population.samples=32",
    ];
    let whole = json(&[&base[..], &["--json"]].concat());
    let mut files = Vec::new();
    for k in 1..=3 {
        let shard = format!("{k}/3");
        let (out, err, code) = rwsim(&[&base[..], &["--shard", &shard]].concat());
        assert_eq!(code, Some(0), "{err}");
        assert_eq!(out.lines().count(), 1, "one JSON line per shard");
        let p = dir().join(format!("shard{k}.jsonl"));
        std::fs::write(&p, out).unwrap();
        files.push(p.to_str().unwrap().to_string());
    }
    // Any order of the files.
    files.reverse();
    let args: Vec<&str> = std::iter::once("merge")
        .chain(files.iter().map(String::as_str))
        .collect();
    let merged = json(&args);
    assert_eq!(merged, whole);
    // A missing shard is named.
    let (_, err, code) = rwsim(&["merge", &files[0], &files[1]]);
    assert_eq!(code, Some(2));
    assert!(err.contains("ears are missing (indices"), "{err}");
}
