//! Measured human temporal bones: the stapes velocity per ear-canal sound pressure
//! H = V_s / P_ec \[(m/s)/Pa\] (ASTM F2504) of several specimens, and the corridor they span.
//!
//! The shipped data ([`SHIPPED`]) are the three human bones of O'Connell-Rodwell et al. 2024
//! ([`CITATION`]), 48 frequencies from 17.6 Hz to 11 kHz, magnitude in mm/s/Pa and phase in
//! cycles (e^(+i omega t): the velocity leads by about a quarter cycle at low frequencies).
//!
//! The corridor at a frequency f: each bone interpolated linearly in (ln f, ln |H|) and in
//! (ln f, phase), then low = min_b |H_b| / w and high = max_b |H_b| w with the widening
//! w = [`WIDENING`] (three bones are a plausibility band, not a norm). A model value M is inside
//! when low <= M <= high; its deviation is 0 inside, 20 log10(M / high) above and
//! 20 log10(M / low) below \[dB\].

/// The shipped data's file in the repository.
pub const SHIPPED_FILE: &str = "samples/measured-ears/oconnellrodwell2024_human_stapes.csv";

/// The shipped data (a verbatim copy of the published rows, with a two-line header comment).
pub const SHIPPED: &str =
    include_str!("../../samples/measured-ears/oconnellrodwell2024_human_stapes.csv");

/// Where the shipped data come from (CC BY 4.0: cite it wherever it is used).
pub const CITATION: &str =
    "O'Connell-Rodwell CE et al. (2024), PLOS ONE 19(4): e0298535, S2 Data (CC BY 4.0)";

/// Factor by which the bones' range is widened on both sides \[-\].
pub const WIDENING: f64 = 2.0;

/// The most rows a bone file may hold (the shipped one has 144).
const MAX_ROWS: usize = 100_000;

/// One specimen's measurement.
#[derive(Debug, Clone, PartialEq)]
pub struct Bone {
    /// Specimen name (e.g. TB18).
    pub specimen: String,
    /// Frequencies, strictly increasing \[Hz\].
    pub freq_hz: Vec<f64>,
    /// |V_s / P_ec| \[(m/s)/Pa\].
    pub magnitude: Vec<f64>,
    /// Phase of V_s / P_ec, unwrapped along frequency \[deg\].
    pub phase_deg: Vec<f64>,
}

/// The bones' corridor at one frequency.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Corridor {
    /// Frequency \[Hz\].
    pub freq_hz: f64,
    /// Smallest bone magnitude divided by [`WIDENING`] \[(m/s)/Pa\].
    pub low: f64,
    /// Largest bone magnitude times [`WIDENING`] \[(m/s)/Pa\].
    pub high: f64,
    /// Geometric mean of the bones' magnitudes \[(m/s)/Pa\].
    pub geometric_mean: f64,
    /// Smallest and largest bone phase \[deg\].
    pub phase_range_deg: [f64; 2],
    /// Mean of the bones' unwrapped phases \[deg\].
    pub mean_phase_deg: f64,
}

impl Corridor {
    /// The deviation of the model magnitude `m` \[(m/s)/Pa\] from the corridor \[dB\]: 0 inside,
    /// positive above `high`, negative below `low`.
    pub fn deviation_db(&self, m: f64) -> f64 {
        if m > self.high {
            20.0 * (m / self.high).log10()
        } else if m < self.low {
            20.0 * (m / self.low).log10()
        } else {
            0.0
        }
    }
}

/// Reads bone data in the shipped layout: `#` comment lines, a header naming at least the
/// columns `Specimen`, `Freq_x` (Hz), `Mag_y` (mm/s/Pa) and `Phase_y` (cycles), then one row per
/// specimen and frequency, the specimens' rows each in increasing frequency. `file` names it in
/// errors (which give the line and the column).
pub fn parse(file: &str, text: &str) -> Result<Vec<Bone>, String> {
    let mut rd = csv::ReaderBuilder::new()
        .comment(Some(b'#'))
        .trim(csv::Trim::All)
        .from_reader(text.as_bytes());
    let header = rd
        .headers()
        .map_err(|e| format!("{file}: header: {e}"))?
        .clone();
    let cols = columns(file, &header)?;
    let mut bones: Vec<Bone> = Vec::new();
    let mut cycles: Vec<Vec<f64>> = Vec::new();
    for (k, rec) in rd.records().enumerate() {
        if k >= MAX_ROWS {
            return Err(format!("{file}: more than {MAX_ROWS} rows"));
        }
        let rec = rec.map_err(|e| format!("{file}: {e}"))?;
        let line = rec.position().map_or(0, csv::Position::line);
        let Row { specimen, f, m, p } = row(file, line, &rec, cols)?;
        let i = match bones.iter().position(|b| b.specimen == specimen) {
            Some(i) => i,
            None => {
                bones.push(Bone {
                    specimen,
                    freq_hz: Vec::new(),
                    magnitude: Vec::new(),
                    phase_deg: Vec::new(),
                });
                cycles.push(Vec::new());
                bones.len() - 1
            }
        };
        let b = &mut bones[i];
        if let Some(&last) = b.freq_hz.last() {
            if f <= last {
                return Err(format!("{file}:{line}: column `Freq_x`: {f} Hz after {last} Hz for specimen {}: each specimen's frequencies must increase", b.specimen));
            }
        }
        b.freq_hz.push(f);
        b.magnitude.push(m * 1e-3);
        cycles[i].push(p);
    }
    if bones.is_empty() {
        return Err(format!("{file}: no data rows"));
    }
    for (b, c) in bones.iter_mut().zip(&cycles) {
        b.phase_deg = unwrap_cycles(c).iter().map(|p| 360.0 * p).collect();
    }
    Ok(bones)
}

/// The positions of the columns Specimen, Freq_x, Mag_y and Phase_y in `header`.
fn columns(file: &str, header: &csv::StringRecord) -> Result<[usize; 4], String> {
    let col = |name: &str| {
        header
            .iter()
            .position(|h| h == name)
            .ok_or_else(|| format!("{file}: no column `{name}` (the header must name Specimen, Freq_x, Mag_y and Phase_y)"))
    };
    Ok([
        col("Specimen")?,
        col("Freq_x")?,
        col("Mag_y")?,
        col("Phase_y")?,
    ])
}

/// One row: the specimen's name (at most 64 characters), the frequency \[Hz\], |V_s/P_ec| as
/// given \[mm/s/Pa\] and the phase \[cycles\].
struct Row {
    specimen: String,
    f: f64,
    m: f64,
    p: f64,
}

/// The row `rec` at `line`, each number finite and in its range (else the error names the
/// file, the line, the column and what is allowed).
fn row(file: &str, line: u64, rec: &csv::StringRecord, cols: [usize; 4]) -> Result<Row, String> {
    let [c_s, c_f, c_m, c_p] = cols;
    let num = |c: usize, name: &str, ok: &dyn Fn(f64) -> bool, allowed: &str| {
        let cell = rec.get(c).unwrap_or("");
        cell.parse::<f64>()
            .ok()
            .filter(|v| v.is_finite() && ok(*v))
            .ok_or_else(|| {
                let shown: String = cell.chars().take(40).collect();
                format!("{file}:{line}: column `{name}`: `{shown}` is not {allowed}")
            })
    };
    Ok(Row {
        f: num(
            c_f,
            "Freq_x",
            &|v| v > 0.0 && v <= 1e6,
            "a frequency in (0, 1e6] Hz",
        )?,
        m: num(
            c_m,
            "Mag_y",
            &|v| (1e-100..=1e100).contains(&v),
            "a magnitude in [1e-100, 1e100] mm/s/Pa",
        )?,
        p: num(
            c_p,
            "Phase_y",
            &|v| v.abs() <= 1e4,
            "a phase in [-1e4, 1e4] cycles",
        )?,
        specimen: rec.get(c_s).unwrap_or("").chars().take(64).collect(),
    })
}

/// The shipped bones ([`SHIPPED`]).
pub fn shipped() -> Vec<Bone> {
    parse(SHIPPED_FILE, SHIPPED).expect("the shipped bone data parse (a test reads them)")
}

/// Phases in cycles made continuous: each jump of more than half a cycle between neighbours
/// is taken as a wrap and removed.
fn unwrap_cycles(c: &[f64]) -> Vec<f64> {
    let mut shift = 0.0;
    let mut out: Vec<f64> = Vec::with_capacity(c.len());
    for (k, &p) in c.iter().enumerate() {
        if k > 0 {
            shift -= (p - c[k - 1]).round();
        }
        out.push(p + shift);
    }
    out
}

/// `v` at `f` interpolated linearly over ln f between the neighbouring samples of `freqs`;
/// None outside their range.
fn interpolate(freqs: &[f64], v: &[f64], f: f64) -> Option<f64> {
    let j = freqs.partition_point(|&x| x < f);
    if j == freqs.len() || (j == 0 && f < freqs[0]) {
        return None;
    }
    if freqs[j] == f {
        return Some(v[j]);
    }
    let (x0, x1) = (freqs[j - 1].ln(), freqs[j].ln());
    let t = (f.ln() - x0) / (x1 - x0);
    Some(v[j - 1] + t * (v[j] - v[j - 1]))
}

/// The corridor of `bones` at `f` \[Hz\]; None where `f` lies outside a bone's frequencies.
pub fn corridor(bones: &[Bone], f: f64) -> Option<Corridor> {
    let mut mags = Vec::with_capacity(bones.len());
    let mut phases = Vec::with_capacity(bones.len());
    for b in bones {
        let ln_m: Vec<f64> = b.magnitude.iter().map(|m| m.ln()).collect();
        mags.push(interpolate(&b.freq_hz, &ln_m, f)?.exp());
        phases.push(interpolate(&b.freq_hz, &b.phase_deg, f)?);
    }
    let n = bones.len() as f64;
    let fold = |v: &[f64], g: fn(f64, f64) -> f64| v.iter().copied().reduce(g).expect("a bone");
    Some(Corridor {
        freq_hz: f,
        low: fold(&mags, f64::min) / WIDENING,
        high: fold(&mags, f64::max) * WIDENING,
        geometric_mean: (mags.iter().map(|m| m.ln()).sum::<f64>() / n).exp(),
        phase_range_deg: [fold(&phases, f64::min), fold(&phases, f64::max)],
        mean_phase_deg: phases.iter().sum::<f64>() / n,
    })
}

/// The exact centres of the third-octave bands (base 10, IEC 61260: 1000 10^(k/10) Hz) whose
/// nominal centre lies in [`low`, `high`] \[Hz\]: 100 Hz to 8 kHz gives 20 bands, 100 to
/// 7943 Hz.
pub fn third_octave_centres(low: f64, high: f64) -> Vec<f64> {
    (-30..=30)
        .map(|k| 1000.0 * 10f64.powf(f64::from(k) / 10.0))
        .filter(|f| *f >= low * 0.99 && *f <= high * 1.01)
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_shipped_bones_are_three_with_48_frequencies_and_quarter_cycle_lead_at_100_hz() {
        let b = shipped();
        let names: Vec<_> = b.iter().map(|b| b.specimen.as_str()).collect();
        assert_eq!(names, ["TB18", "TB19", "TB20"]);
        for bone in &b {
            assert_eq!(bone.freq_hz.len(), 48);
            // The published rows: 17.578 Hz first, 10998.047 Hz last, TB18 at 17.578 Hz 0.003299582 mm/s/Pa.
            assert_eq!(bone.freq_hz[0], 17.578);
            assert_eq!(bone.freq_hz[47], 10998.047);
            let k = bone.freq_hz.iter().position(|&f| f == 99.609).unwrap();
            assert!(
                (70.0..140.0).contains(&bone.phase_deg[k]),
                "{}",
                bone.phase_deg[k]
            );
        }
        assert_eq!(b[0].magnitude[0], 0.003299582e-3);
    }

    #[test]
    fn unwrapping_removes_whole_cycles_only() {
        let u = unwrap_cycles(&[0.4, 0.45, -0.5, -0.45, 0.6]);
        let want = [0.4, 0.45, 0.5, 0.55, 0.6];
        for (a, b) in u.iter().zip(want) {
            assert!((a - b).abs() < 1e-12, "{u:?}");
        }
    }

    #[test]
    fn the_corridor_interpolates_in_log_frequency_and_widens_by_two() {
        let bone = |name: &str, m0: f64| Bone {
            specimen: name.into(),
            freq_hz: vec![100.0, 400.0],
            magnitude: vec![m0, 4.0 * m0],
            phase_deg: vec![90.0, 0.0],
        };
        let b = [bone("a", 1.0), bone("b", 4.0)];
        // At 200 Hz, halfway in ln f: each magnitude is its geometric halfway (x2), the phase 45.
        let c = corridor(&b, 200.0).unwrap();
        assert!(
            (c.low - 1.0).abs() < 1e-12 && (c.high - 16.0).abs() < 1e-12,
            "{c:?}"
        );
        assert!((c.geometric_mean - 4.0).abs() < 1e-12);
        assert!((c.mean_phase_deg - 45.0).abs() < 1e-12);
        assert_eq!(c.deviation_db(5.0), 0.0);
        assert!((c.deviation_db(160.0) - 20.0).abs() < 1e-12);
        assert!((c.deviation_db(0.1) + 20.0).abs() < 1e-12);
        assert!(corridor(&b, 50.0).is_none() && corridor(&b, 401.0).is_none());
    }

    #[test]
    fn twenty_third_octave_bands_span_100_hz_to_8_khz() {
        let c = third_octave_centres(100.0, 8000.0);
        assert_eq!(c.len(), 20);
        assert!((c[0] - 100.0).abs() < 1e-9 && (c[19] - 7943.28).abs() < 0.01);
    }

    #[test]
    fn bad_rows_are_refused_with_file_line_and_column() {
        let text = "# c\nSpecimen,Freq_x,Mag_y,Phase_y\nA,100,0.1,0.2\nA,90,0.1,0.2\n";
        let e = parse("b.csv", text).unwrap_err();
        assert!(e.starts_with("b.csv:4: column `Freq_x`"), "{e}");
        let e = parse("b.csv", "Specimen,Freq_x,Mag_y,Phase_y\nA,100,nan,0\n").unwrap_err();
        assert!(e.starts_with("b.csv:2: column `Mag_y`"), "{e}");
        let e = parse("b.csv", "Specimen,Freq_x\nA,100\n").unwrap_err();
        assert!(e.contains("no column `Mag_y`"), "{e}");
    }
}
