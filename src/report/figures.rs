//! The paper's figures and the time-domain figures (`rwsim figures`), from the shipped
//! scenarios, as SVG and PNG:
//! - fig4: the RWM's Kelvin parameters over displacement, Table 1 and the cubic fits (Fig. 4);
//! - fig5b (forward.toml), fig9b (actuator.toml), fig11 (preload.toml: 11b |G_act|, 11a
//!   L_eq,max), fig12a (suspension.toml), fig13 (layer.toml): the frequency-domain panels;
//! - liftoff_trajectory: contact force and gap over the last periods of the default run;
//! - creep: the contact force of a held infeed, stiff against compliant suspension (Fig. 12b);
//! - measured_ears: the reference and the measured ear against three temporal bones.
//!
//! PNGs are rendered from the SVGs by resvg with the system's fonts (DejaVu Sans or any
//! sans-serif); on a machine without fonts their text is missing, the SVGs are complete.

use super::plot::{write_freq_svg, write_panels_svg, Panel, PlotError};
use crate::analysis::prepare::{simulate_ear, transient_settings};
use crate::scenario::{self, ScenarioSet};
use crate::system::RWM;
use crate::transient::Capture;
use std::path::{Path, PathBuf};

/// The shipped scenarios the figures use: (name, text).
const SCENARIOS: [(&str, &str); 7] = [
    ("forward.toml", include_str!("../../scenarios/forward.toml")),
    (
        "actuator.toml",
        include_str!("../../scenarios/actuator.toml"),
    ),
    ("preload.toml", include_str!("../../scenarios/preload.toml")),
    (
        "suspension.toml",
        include_str!("../../scenarios/suspension.toml"),
    ),
    ("layer.toml", include_str!("../../scenarios/layer.toml")),
    ("liftoff.toml", include_str!("../../scenarios/liftoff.toml")),
    ("creep.toml", include_str!("../../scenarios/creep.toml")),
];

fn load(name: &str) -> Result<ScenarioSet, PlotError> {
    let (_, text) = SCENARIOS
        .iter()
        .find(|(n, _)| *n == name)
        .expect("a shipped scenario");
    scenario::load_str(&format!("scenarios/{name}"), text, &[]).map_err(|e| PlotError {
        file: name.into(),
        message: e.to_string(),
    })
}

/// The PNG that [`svg_to_png`] writes beside `svg`.
pub fn png_beside(svg: &Path) -> PathBuf {
    svg.with_extension("png")
}

/// Renders `svg` to a PNG beside it (written atomically; the caller checks that path as an
/// output, [`png_beside`]).
pub fn svg_to_png(svg: &Path) -> Result<PathBuf, PlotError> {
    let png = png_beside(svg);
    let err = |m: String| PlotError {
        file: png.display().to_string(),
        message: m,
    };
    let data = std::fs::read(svg).map_err(|e| err(e.to_string()))?;
    let mut opt = resvg::usvg::Options::default();
    opt.fontdb_mut().load_system_fonts();
    opt.fontdb_mut().set_sans_serif_family("DejaVu Sans");
    let tree = resvg::usvg::Tree::from_data(&data, &opt).map_err(|e| err(e.to_string()))?;
    let size = tree.size().to_int_size();
    let mut pix = resvg::tiny_skia::Pixmap::new(size.width(), size.height())
        .ok_or_else(|| err("empty image".into()))?;
    pix.fill(resvg::tiny_skia::Color::WHITE);
    resvg::render(
        &tree,
        resvg::tiny_skia::Transform::default(),
        &mut pix.as_mut(),
    );
    let bytes = pix.encode_png().map_err(|e| err(e.to_string()))?;
    crate::files::write_atomic_bytes(&png, &bytes).map_err(|e| err(e.message))?;
    Ok(png)
}

fn fig4(path: &Path) -> Result<(), PlotError> {
    let set = load("liftoff.toml")?;
    let law = &set.cases[0].validated.model.ear.rwm;
    let ys: Vec<f64> = (0..=130).map(|i| i as f64 * 1e-6).collect();
    let curve = |f: &dyn Fn(f64) -> f64| ys.iter().map(|&y| (y * 1e6, f(y))).collect::<Vec<_>>();
    let table = |v: &[f64]| {
        law.step_displacements_m
            .iter()
            .zip(v)
            .map(|(y, c)| (y * 1e6, *c))
            .collect::<Vec<_>>()
    };
    use crate::reference::table1;
    write_panels_svg(
        path,
        &[
            Panel {
                title: "RWM stiffnesses over displacement (Fig. 4): Table 1 and cubic fits",
                x_label: "indentation y [um]",
                y_label: "stiffness [N/m]",
                log_x: false,
                log_y: false,
                lines: vec![
                    ("c1 fit".into(), curve(&|y| law.c1_n_per_m(y))),
                    ("c2 fit".into(), curve(&|y| law.c2_n_per_m(y))),
                ],
                markers: vec![
                    ("c1 Table 1".into(), table(&table1::C1_N_PER_M)),
                    ("c2 Table 1".into(), table(&table1::C2_N_PER_M)),
                ],
            },
            Panel {
                title: "RWM damping over displacement (Fig. 4)",
                x_label: "indentation y [um]",
                y_label: "d2 [N s/m]",
                log_x: false,
                log_y: false,
                lines: vec![("d2 fit".into(), curve(&|y| law.d2_ns_per_m(y)))],
                markers: vec![("d2 Table 1".into(), table(&table1::D2_NS_PER_M))],
            },
        ],
    )
}

/// The samples of a shipped case's run (its preload set-up and excitation) with the
/// transient settings `t`.
fn trajectory(
    name: &str,
    case: &crate::scenario::Case,
    t: &crate::scenario::types::TransientSpec,
) -> Result<Capture<{ crate::system::state::N }>, PlotError> {
    let e = |m: String| PlotError {
        file: name.into(),
        message: m,
    };
    let p = crate::analysis::prepare::prepare(case).map_err(|x| e(x.to_string()))?;
    let mut cap = Capture::default();
    simulate_ear(
        &p.tm,
        &p.excitation,
        &transient_settings(t, &case.scenario.excitation),
        &mut cap,
    )
    .map_err(|x| e(x.to_string()))?;
    Ok(cap)
}

fn liftoff_trajectory(path: &Path) -> Result<(), PlotError> {
    let set = load("liftoff.toml")?;
    let case = &set.cases[0];
    let mut t = case.scenario.transient.clone();
    t.samples_per_period = 200.0;
    let cap = trajectory("liftoff.toml", case, &t)?;
    let t_end = cap.samples.last().map_or(0.0, |s| s.t_s);
    let last: Vec<_> = cap
        .samples
        .iter()
        .filter(|s| s.t_s >= t_end - 4e-3)
        .collect();
    let force: Vec<(f64, f64)> = last
        .iter()
        .map(|s| (s.t_s * 1e3, s.contacts[RWM].lambda_n * 1e3))
        .collect();
    let gap: Vec<(f64, f64)> = last
        .iter()
        .map(|s| (s.t_s * 1e3, s.contacts[RWM].gap_m * 1e9))
        .collect();
    let fe: Vec<(f64, f64)> = last
        .iter()
        .map(|s| (s.t_s * 1e3, s.input_n * 1e3))
        .collect();
    write_panels_svg(
        path,
        &[
            Panel {
                title: "Lift-off at 1 mN, 1 kHz, 1.1 F_e,ad: contact force and actuator force",
                x_label: "time [ms]",
                y_label: "force [mN]",
                log_x: false,
                log_y: false,
                lines: vec![
                    ("contact force lambda".into(), force),
                    ("actuator force F_e".into(), fe),
                ],
                markers: vec![],
            },
            Panel {
                title: "Gap between housing and RWM",
                x_label: "time [ms]",
                y_label: "gap [nm]",
                log_x: false,
                log_y: false,
                lines: vec![("gap g".into(), gap)],
                markers: vec![],
            },
        ],
    )
}

fn creep(path: &Path) -> Result<(), PlotError> {
    let set = load("creep.toml")?;
    let mut force = Vec::new();
    let mut lost = Vec::new();
    for case in &set.cases {
        let cap = trajectory("creep.toml", case, &case.scenario.transient)?;
        let start = cap
            .samples
            .first()
            .map_or(1.0, |s| s.contacts[RWM].lambda_n);
        let held = || cap.samples.iter().filter(|s| s.t_s > 0.0);
        force.push((
            case.label.clone(),
            held()
                .map(|s| (s.t_s, s.contacts[RWM].lambda_n * 1e3))
                .collect(),
        ));
        // The compliant suspension loses 0.6 %: on the force axis it is a flat line, so the
        // loss is drawn on its own logarithmic axis too.
        lost.push((
            case.label.clone(),
            held()
                .map(|s| (s.t_s, 100.0 * (1.0 - s.contacts[RWM].lambda_n / start)))
                .collect(),
        ));
    }
    write_panels_svg(
        path,
        &[
            Panel {
                title: "Preload creep with the infeed held (1 mN applied quickly)",
                x_label: "time [s]",
                y_label: "contact force [mN]",
                log_x: true,
                log_y: false,
                lines: force,
                markers: vec![],
            },
            Panel {
                title: "Preload lost: stiff vs compliant suspension",
                x_label: "time [s]",
                y_label: "preload lost [%]",
                log_x: true,
                log_y: true,
                lines: lost,
                markers: vec![],
            },
        ],
    )
}

/// The reference ear and the measured ear (`scenarios/measured-ear.toml`) against the three
/// shipped temporal bones, 100 Hz to 11 kHz: |V_s/P_ec| with the bones' corridor (their range
/// widened by 2), and the phase (each curve unwrapped along frequency).
fn measured_ears(path: &Path) -> Result<(), PlotError> {
    use crate::analysis::freq::stapes_velocity_per_pressure;
    use crate::measure::temporal_bones::{corridor, shipped, WIDENING};
    let bones = shipped();
    let freqs: Vec<f64> = (0..=240)
        .map(|i| 100.0 * 110f64.powf(f64::from(i) / 240.0))
        .collect();
    let (mut mags, mut phases) = (Vec::new(), Vec::new());
    for set in crate::analysis::measured_ears::builtin_sets() {
        let case = &set.cases[0];
        let m = &case.validated.model;
        let lin = crate::linear::LinearModel::forward(&m.ear);
        let v: Vec<(f64, nalgebra::Complex<f64>)> = freqs
            .iter()
            .filter_map(|&f| {
                let y = lin.respond(f)?.y_s?;
                Some((f, stapes_velocity_per_pressure(y, f, m.tm_area_m2)))
            })
            .collect();
        let mut unwrapped: Vec<(f64, f64)> = Vec::with_capacity(v.len());
        for (k, (f, h)) in v.iter().enumerate() {
            let mut a = h.arg().to_degrees();
            if let Some(&(_, prev)) = unwrapped.get(k.wrapping_sub(1)) {
                a -= 360.0 * ((a - prev) / 360.0).round();
            }
            unwrapped.push((*f, a));
        }
        mags.push((
            case.label.clone(),
            v.iter().map(|(f, h)| (*f, h.norm() * 1e3)).collect(),
        ));
        phases.push((case.label.clone(), unwrapped));
    }
    let edge = |pick: fn(&crate::measure::temporal_bones::Corridor) -> f64| {
        freqs
            .iter()
            .filter_map(|&f| corridor(&bones, f).map(|c| (f, pick(&c) * 1e3)))
            .collect::<Vec<_>>()
    };
    mags.push((format!("lowest bone / {WIDENING}"), edge(|c| c.low)));
    mags.push((format!("highest bone x {WIDENING}"), edge(|c| c.high)));
    // The bones take the colours after the four curves (empty sets hold those slots).
    let points = |v: &dyn Fn(&crate::measure::temporal_bones::Bone, usize) -> f64| {
        let mut m: Vec<(String, Vec<(f64, f64)>)> = vec![(String::new(), Vec::new()); 4];
        m.extend(bones.iter().map(|b| {
            let pts = (0..b.freq_hz.len())
                .filter(|&k| b.freq_hz[k] >= 90.0)
                .map(|k| (b.freq_hz[k], v(b, k)))
                .collect();
            (b.specimen.clone(), pts)
        }));
        m
    };
    write_panels_svg(
        path,
        &[
            Panel {
                title:
                    "|V_s/P_ec|: the model's ears and three temporal bones (O'Connell-Rodwell 2024)",
                x_label: "frequency [Hz]",
                y_label: "|V_s/P_ec| [mm/s/Pa]",
                log_x: true,
                log_y: true,
                lines: mags,
                markers: points(&|b, k| b.magnitude[k] * 1e3),
            },
            Panel {
                title: "Phase of V_s/P_ec (e^(+i omega t)), unwrapped",
                x_label: "frequency [Hz]",
                y_label: "phase [deg]",
                log_x: true,
                log_y: false,
                lines: phases,
                markers: points(&|b, k| b.phase_deg[k]),
            },
        ],
    )
}

/// The frequency-domain figures: (figure, scenario).
const FREQ_FIGURES: [(&str, &str); 5] = [
    ("fig5b", "forward.toml"),
    ("fig9b", "actuator.toml"),
    ("fig11", "preload.toml"),
    ("fig12a", "suspension.toml"),
    ("fig13", "layer.toml"),
];

/// A figure drawn into its SVG file.
type Draw = fn(&Path) -> Result<(), PlotError>;

/// The other figures: (figure, how it is drawn).
const DRAWN: [(&str, Draw); 4] = [
    ("fig4", fig4),
    ("liftoff_trajectory", liftoff_trajectory),
    ("creep", creep),
    ("measured_ears", measured_ears),
];

/// The figures' names, in the order they are written.
fn names() -> impl Iterator<Item = &'static str> {
    FREQ_FIGURES
        .iter()
        .map(|(n, _)| *n)
        .chain(DRAWN.iter().map(|(n, _)| *n))
}

/// Every file that [`write_all`] writes into `dir`, with its kind: each figure's SVG and the
/// PNG beside it. The caller checks them as outputs before writing
/// ([`crate::files::check_outputs`]), as for every other output.
pub fn outputs(dir: &Path) -> Vec<(PathBuf, crate::files::Kind)> {
    names()
        .flat_map(|n| {
            let svg = dir.join(format!("{n}.svg"));
            let png = png_beside(&svg);
            [
                (svg, crate::files::Kind::Svg),
                (png, crate::files::Kind::Png),
            ]
        })
        .collect()
}

/// Writes every figure into `dir` as SVG and PNG ([`outputs`]); returns the files written.
pub fn write_all(dir: &Path) -> Result<Vec<PathBuf>, PlotError> {
    std::fs::create_dir_all(dir).map_err(|e| PlotError {
        file: dir.display().to_string(),
        message: e.to_string(),
    })?;
    let mut svgs = Vec::new();
    for (name, scenario) in FREQ_FIGURES {
        let set = load(scenario)?;
        let report = crate::analysis::freq::run(&set).map_err(|e| PlotError {
            file: scenario.into(),
            message: e.to_string(),
        })?;
        let p = dir.join(format!("{name}.svg"));
        write_freq_svg(&report, &p)?;
        svgs.push(p);
    }
    for (name, draw) in DRAWN {
        let p = dir.join(format!("{name}.svg"));
        draw(&p)?;
        svgs.push(p);
    }
    let mut out = Vec::new();
    for s in svgs {
        let png = svg_to_png(&s)?;
        out.push(s);
        out.push(png);
    }
    Ok(out)
}
