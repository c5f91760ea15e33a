//! The model against measured ears (`rwsim check`, its second section): an ear's forward
//! stapes velocity per ear-canal pressure V_s / P_ec = i 2 pi f A_tm (y_s / F)
//! ([`super::freq::stapes_velocity_per_pressure`]) at the exact centres of the third-octave
//! bands from 100 Hz to 8 kHz, against the corridor of the shipped temporal bones
//! ([`crate::measure::temporal_bones`]: their range widened by 2 on both sides).
//!
//! A report, not a pass: a band outside the corridor is shown with its deviation in dB, and
//! nothing fails. The reference ear (Table 2) holds from 100 Hz to about 3 kHz except at its
//! sharp resonance; the measured ear (`scenarios/measured-ear.toml`, fitted to the same bones)
//! holds over more of the band (docs/MODEL.md, "Against measured ears").

use super::freq::stapes_velocity_per_pressure;
use crate::linear::LinearModel;
use crate::measure::temporal_bones::{self, Bone, Corridor};
use crate::scenario::{self, Case, ScenarioSet};
use serde::Serialize;

/// The band compared \[Hz\]: the nominal third-octave centres 100 Hz to 8 kHz.
pub const BAND_HZ: [f64; 2] = [100.0, 8000.0];

/// The shipped measured ear: (file, text).
pub const MEASURED_EAR: (&str, &str) = (
    "scenarios/measured-ear.toml",
    include_str!("../../scenarios/measured-ear.toml"),
);

/// The reference ear as a scenario: (name, text).
const REFERENCE_EAR: (&str, &str) = (
    "<reference ear>",
    "description = \"The paper's ear (Table 2)\"\nconfiguration = \"forward\"\n[[cases]]\nlabel = \"reference ear\"\n",
);

/// One third-octave band of one ear.
#[derive(Debug, Clone, Serialize)]
pub struct BandRow {
    /// Exact band centre \[Hz\].
    pub band_hz: f64,
    /// The model's |V_s / P_ec| \[(m/s)/Pa\].
    pub model_m_per_s_per_pa: f64,
    /// The model's phase of V_s / P_ec, e^(+i omega t), in (-180, 180] \[deg\].
    pub model_phase_deg: f64,
    /// The corridor's lower edge: the lowest bone / 2 \[(m/s)/Pa\].
    pub low_m_per_s_per_pa: f64,
    /// The corridor's upper edge: the highest bone x 2 \[(m/s)/Pa\].
    pub high_m_per_s_per_pa: f64,
    /// Geometric mean of the bones \[(m/s)/Pa\].
    pub bones_geometric_mean_m_per_s_per_pa: f64,
    /// Whether the model lies within the corridor.
    pub inside: bool,
    /// 0 inside; 20 log10(model / edge) outside, positive above \[dB\].
    pub deviation_db: f64,
    /// The model's phase minus the bones' mean phase, wrapped into (-180, 180] \[deg\].
    pub phase_minus_bones_deg: f64,
}

/// One ear against the bones.
#[derive(Debug, Clone, Serialize)]
pub struct EarReport {
    /// Scenario file (or `<reference ear>`).
    pub scenario: String,
    /// Case label.
    pub case: String,
    /// One row per band.
    pub bands: Vec<BandRow>,
    /// How many bands lie within the corridor.
    pub inside: usize,
    /// The deviation of largest magnitude over the bands (0 when all are inside) \[dB\].
    pub worst_deviation_db: f64,
    /// Its band \[Hz\] (absent when all bands are inside).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub worst_band_hz: Option<f64>,
    /// The longest run of consecutive bands inside the corridor: its lowest and highest
    /// centre \[Hz\] (absent when no band is inside).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub holds_hz: Option<[f64; 2]>,
}

/// The section of `rwsim check`: the data, the widening and the ears.
#[derive(Debug, Clone, Serialize)]
pub struct MeasuredEars {
    /// Where the bones come from.
    pub data: &'static str,
    /// The shipped file.
    pub file: &'static str,
    /// Specimens.
    pub specimens: Vec<String>,
    /// Widening of the bones' range on each side \[-\].
    pub widening: f64,
    /// The ears compared.
    pub ears: Vec<EarReport>,
}

/// The built-in comparison: the reference ear and the shipped measured ear.
pub fn builtin_sets() -> Vec<ScenarioSet> {
    [REFERENCE_EAR, MEASURED_EAR]
        .iter()
        .map(|(f, t)| scenario::load_str(f, t, &[]).expect("the built-in ears are valid"))
        .collect()
}

/// Every forward case of `sets` against the shipped bones; None when no case is forward.
pub fn compare(sets: &[ScenarioSet]) -> Option<MeasuredEars> {
    let bones = temporal_bones::shipped();
    let ears: Vec<EarReport> = sets
        .iter()
        .flat_map(|s| s.cases.iter().map(move |c| (s, c)))
        .filter(|(_, c)| c.validated.model.configuration == crate::model::Configuration::Forward)
        .map(|(s, c)| compare_case(&s.file, c, &bones))
        .collect();
    (!ears.is_empty()).then(|| MeasuredEars {
        data: temporal_bones::CITATION,
        file: temporal_bones::SHIPPED_FILE,
        specimens: bones.iter().map(|b| b.specimen.clone()).collect(),
        widening: temporal_bones::WIDENING,
        ears,
    })
}

/// The ear of `case` against `bones` over [`BAND_HZ`].
pub fn compare_case(file: &str, case: &Case, bones: &[Bone]) -> EarReport {
    let model = &case.validated.model;
    let lin = LinearModel::forward(&model.ear);
    let bands: Vec<BandRow> = temporal_bones::third_octave_centres(BAND_HZ[0], BAND_HZ[1])
        .into_iter()
        .filter_map(|f| {
            let c = temporal_bones::corridor(bones, f)?;
            let y = lin.respond(f)?.y_s?;
            Some(row(
                &c,
                stapes_velocity_per_pressure(y, f, model.tm_area_m2),
            ))
        })
        .collect();
    summarize(file, &case.label, bands)
}

fn row(c: &Corridor, v: nalgebra::Complex<f64>) -> BandRow {
    let (m, phase) = (v.norm(), v.arg().to_degrees());
    let deviation_db = c.deviation_db(m);
    BandRow {
        band_hz: c.freq_hz,
        model_m_per_s_per_pa: m,
        model_phase_deg: phase,
        low_m_per_s_per_pa: c.low,
        high_m_per_s_per_pa: c.high,
        bones_geometric_mean_m_per_s_per_pa: c.geometric_mean,
        inside: deviation_db == 0.0,
        deviation_db,
        phase_minus_bones_deg: wrap_deg(phase - c.mean_phase_deg),
    }
}

/// `a` wrapped into (-180, 180] \[deg\].
fn wrap_deg(a: f64) -> f64 {
    let w = a - 360.0 * (a / 360.0).round();
    if w <= -180.0 {
        w + 360.0
    } else {
        w
    }
}

fn summarize(file: &str, case: &str, bands: Vec<BandRow>) -> EarReport {
    let worst = bands
        .iter()
        .filter(|b| !b.inside)
        .max_by(|a, b| a.deviation_db.abs().total_cmp(&b.deviation_db.abs()));
    let mut best: Option<[usize; 2]> = None;
    let mut start = None;
    for (i, b) in bands.iter().enumerate() {
        match (b.inside, start) {
            (true, None) => start = Some(i),
            (false, Some(s)) => {
                start = None;
                best = longer(best, [s, i - 1]);
            }
            _ => {}
        }
    }
    if let Some(s) = start {
        best = longer(best, [s, bands.len() - 1]);
    }
    EarReport {
        scenario: file.to_string(),
        case: case.to_string(),
        inside: bands.iter().filter(|b| b.inside).count(),
        worst_deviation_db: worst.map_or(0.0, |b| b.deviation_db),
        worst_band_hz: worst.map(|b| b.band_hz),
        holds_hz: best.map(|[a, b]| [bands[a].band_hz, bands[b].band_hz]),
        bands,
    }
}

/// The longer of two runs of band indices (the first on a tie).
fn longer(a: Option<[usize; 2]>, b: [usize; 2]) -> Option<[usize; 2]> {
    match a {
        Some(x) if x[1] - x[0] >= b[1] - b[0] => Some(x),
        _ => Some(b),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn phases_wrap_into_the_half_open_interval() {
        for (a, w) in [
            (190.0, -170.0),
            (-180.0, 180.0),
            (540.0, 180.0),
            (-725.0, -5.0),
        ] {
            assert!((wrap_deg(a) - w).abs() < 1e-12, "{a} -> {}", wrap_deg(a));
        }
    }

    #[test]
    fn the_longest_run_inside_and_the_worst_band_are_found() {
        let band = |f: f64, dev: f64| BandRow {
            band_hz: f,
            model_m_per_s_per_pa: 1.0,
            model_phase_deg: 0.0,
            low_m_per_s_per_pa: 0.5,
            high_m_per_s_per_pa: 2.0,
            bones_geometric_mean_m_per_s_per_pa: 1.0,
            inside: dev == 0.0,
            deviation_db: dev,
            phase_minus_bones_deg: 0.0,
        };
        let r = summarize(
            "s",
            "c",
            vec![
                band(1.0, 0.0),
                band(2.0, 3.0),
                band(3.0, 0.0),
                band(4.0, 0.0),
                band(5.0, -7.0),
                band(6.0, 0.0),
            ],
        );
        assert_eq!(r.inside, 4);
        assert_eq!(r.holds_hz, Some([3.0, 4.0]));
        assert_eq!((r.worst_deviation_db, r.worst_band_hz), (-7.0, Some(5.0)));
    }
}
