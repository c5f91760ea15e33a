//! Comparison of two recordings of the same case (`rwsim verify`, `rwsim diff`): their events
//! one to one, the counts per kind, the summary fields and, optionally, the sampled channels.
//!
//! Events are aligned in time order: two events of the same kind and contact within the time
//! tolerance match; within half the spacing to the reference's nearest event of that kind and
//! contact they are the same event, moved; otherwise the reference's is missing and the
//! candidate's added.

mod samples;

pub use samples::{compare_samples, refused_sample_schemas, SAMPLED_TOPICS};

use super::inspect::Inspection;
use serde::Serialize;
use std::collections::BTreeMap;

/// What counts as equal.
#[derive(Debug, Clone, Copy, Serialize, PartialEq)]
pub struct Tolerances {
    /// Event times \[s\].
    pub time_s: f64,
    /// Velocities at events, relative \[-\] (plus `velocity_abs_m_per_s`).
    pub velocity_rel: f64,
    /// Velocities at events, absolute floor \[m/s\].
    pub velocity_abs_m_per_s: f64,
    /// Summary numbers, relative \[-\] (plus a floor per unit: 1e-9 N, 1e-12 m, 1e-3 %).
    pub summary_rel: f64,
    /// Sampled channels (`--samples`): the largest deviation relative to the field's largest
    /// magnitude in the reference \[-\].
    pub samples_rel: f64,
}

impl Tolerances {
    /// The defaults for a reference integrated at relative tolerance `rtol`: event times to
    /// 1 ns at rtol = 1e-8 (the engine's event times move by less when its tolerances tighten
    /// 100-fold), in proportion above; velocities and summary numbers to 1e-4 relative (the
    /// velocities at located events are as accurate as the integration, about 1e-5).
    pub fn for_rtol(rtol: f64) -> Self {
        let scale = if rtol.is_finite() && rtol > 1e-8 {
            rtol / 1e-8
        } else {
            1.0
        };
        Self {
            time_s: 1e-9 * scale,
            velocity_rel: 1e-4,
            velocity_abs_m_per_s: 1e-8,
            summary_rel: 1e-4,
            samples_rel: 1e-6,
        }
    }
}

/// An event by kind, contact and time.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct EventAt {
    /// lift_off, impact, contact, error or interrupted.
    pub kind: String,
    /// The contact ("rwm", "niche_wall"), empty for run events.
    pub contact: String,
    /// Time \[s\].
    pub t_s: f64,
}

/// An event found in both, at different times.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct Moved {
    /// The reference's event.
    pub reference: EventAt,
    /// The candidate's time \[s\].
    pub candidate_t_s: f64,
    /// candidate - reference \[s\].
    pub shift_s: f64,
}

/// A velocity of a matched event that differs.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct VelocityDiff {
    /// The event.
    pub event: EventAt,
    /// `velocities_before_m_per_s[i]` or `velocities_after_m_per_s[i]`.
    pub field: String,
    /// Reference value \[m/s\].
    pub reference: f64,
    /// Candidate value \[m/s\].
    pub candidate: f64,
}

/// Events of one kind at one contact in both recordings.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct KindCount {
    /// Kind.
    pub kind: String,
    /// Contact.
    pub contact: String,
    /// In the reference.
    pub reference: usize,
    /// In the candidate.
    pub candidate: usize,
}

/// A summary field in both recordings.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct FieldDiff {
    /// The `/summary` key.
    pub field: String,
    /// Reference value (absent when the reference has none).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub reference: Option<f64>,
    /// Candidate value.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub candidate: Option<f64>,
    /// Allowed difference (in the field's unit).
    pub tolerance: f64,
    /// Within it.
    pub ok: bool,
}

/// The largest deviation of one sampled field.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct SampleDiff {
    /// Channel.
    pub topic: String,
    /// Field.
    pub field: String,
    /// Largest |candidate - reference| over samples at the same time.
    pub max_deviation: f64,
    /// Largest |reference| (the scale of the relative tolerance).
    pub max_abs_reference: f64,
    /// Within the tolerance.
    pub ok: bool,
}

/// The comparison of a candidate recording with a reference.
#[derive(Debug, Clone, Serialize)]
pub struct Comparison {
    /// Whether everything compared is within its tolerance.
    pub matches: bool,
    /// The tolerances used.
    pub tolerances: Tolerances,
    /// Events in the reference and in the candidate.
    pub event_counts: [usize; 2],
    /// Events matched within the time tolerance.
    pub matched: usize,
    /// Counts per kind and contact.
    pub counts: Vec<KindCount>,
    /// The first difference in time order, in words.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub first_difference: Option<String>,
    /// The largest |time shift| of an event found in both \[s\].
    pub max_time_shift_s: f64,
    /// Events found in both at different times.
    pub moved: Vec<Moved>,
    /// Reference events the candidate lacks.
    pub missing: Vec<EventAt>,
    /// Candidate events the reference lacks.
    pub added: Vec<EventAt>,
    /// Velocities of matched events that differ.
    pub velocities: Vec<VelocityDiff>,
    /// Summary fields.
    pub summary: Vec<FieldDiff>,
    /// Sampled channels (with `--samples`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub samples: Option<Vec<SampleDiff>>,
}

fn event_at(e: &serde_json::Value) -> EventAt {
    EventAt {
        kind: e["kind"].as_str().unwrap_or("?").to_string(),
        contact: e["contact"].as_str().unwrap_or("").to_string(),
        t_s: e["t_s"].as_f64().unwrap_or(0.0),
    }
}

/// Half the time to the nearest other event of the same kind and contact in `events` (the
/// window within which a candidate's event is the same event, moved) \[s\].
fn half_spacing(events: &[EventAt], i: usize) -> f64 {
    let e = &events[i];
    events
        .iter()
        .enumerate()
        .filter(|(j, o)| *j != i && o.kind == e.kind && o.contact == e.contact)
        .map(|(_, o)| (o.t_s - e.t_s).abs())
        .fold(f64::INFINITY, f64::min)
        / 2.0
}

/// Compares the velocities of two matched events.
fn velocity_diffs(
    r: &serde_json::Value,
    c: &serde_json::Value,
    at: &EventAt,
    tol: &Tolerances,
    out: &mut Vec<VelocityDiff>,
) {
    for key in ["velocities_before_m_per_s", "velocities_after_m_per_s"] {
        let (Some(a), Some(b)) = (r[key].as_array(), c[key].as_array()) else {
            continue;
        };
        for (i, (x, y)) in a.iter().zip(b).enumerate() {
            let (x, y) = (x.as_f64().unwrap_or(0.0), y.as_f64().unwrap_or(0.0));
            if (x - y).abs() > tol.velocity_rel * x.abs() + tol.velocity_abs_m_per_s {
                out.push(VelocityDiff {
                    event: at.clone(),
                    field: format!("{key}[{i}]"),
                    reference: x,
                    candidate: y,
                });
            }
        }
    }
}

/// The summary fields compared, with the floor of their tolerance in their unit.
const SUMMARY_FIELDS: [(&str, f64); 8] = [
    ("lift_off_count", 0.0),
    ("wall_contacts", 0.0),
    ("first_lift_off_s", f64::NAN), // the event-time tolerance
    ("min_contact_force_n", 1e-9),
    ("max_gap_m", 1e-12),
    ("contact_force_end_n", 1e-9),
    ("thd_percent", 1e-3),
    ("thd_contact_force_percent", 1e-3),
];

fn summary_diffs(r: &Inspection, c: &Inspection, tol: &Tolerances) -> Vec<FieldDiff> {
    let get = |i: &Inspection, k: &str| i.summary.as_ref().and_then(|s| s[k].as_f64());
    SUMMARY_FIELDS
        .iter()
        .filter_map(|&(field, floor)| {
            let (a, b) = (get(r, field), get(c, field));
            if a.is_none() && b.is_none() {
                return None;
            }
            let tolerance = match (field, a) {
                ("first_lift_off_s", _) => tol.time_s,
                (_, Some(x)) if floor > 0.0 => tol.summary_rel * x.abs() + floor,
                _ => 0.0,
            };
            let ok = match (a, b) {
                (Some(x), Some(y)) => (x - y).abs() <= tolerance,
                _ => false,
            };
            Some(FieldDiff {
                field: field.to_string(),
                reference: a,
                candidate: b,
                tolerance,
                ok,
            })
        })
        .collect()
}

/// Compares `candidate` with `reference`.
pub fn compare(reference: &Inspection, candidate: &Inspection, tol: &Tolerances) -> Comparison {
    let (re, ce) = (&reference.events, &candidate.events);
    let ra: Vec<EventAt> = re.iter().map(event_at).collect();
    let ca: Vec<EventAt> = ce.iter().map(event_at).collect();
    let (mut i, mut j) = (0, 0);
    let (mut matched, mut moved, mut missing, mut added) = (0, Vec::new(), Vec::new(), Vec::new());
    let mut velocities = Vec::new();
    let mut max_shift: f64 = 0.0;
    while i < ra.len() && j < ca.len() {
        let (a, b) = (&ra[i], &ca[j]);
        let same = a.kind == b.kind && a.contact == b.contact;
        let dt = b.t_s - a.t_s;
        if same && dt.abs() <= tol.time_s {
            matched += 1;
            max_shift = max_shift.max(dt.abs());
            velocity_diffs(&re[i], &ce[j], a, tol, &mut velocities);
            (i, j) = (i + 1, j + 1);
        } else if same && dt.abs() < half_spacing(&ra, i) {
            max_shift = max_shift.max(dt.abs());
            moved.push(Moved {
                reference: a.clone(),
                candidate_t_s: b.t_s,
                shift_s: dt,
            });
            (i, j) = (i + 1, j + 1);
        } else if a.t_s <= b.t_s {
            missing.push(a.clone());
            i += 1;
        } else {
            added.push(b.clone());
            j += 1;
        }
    }
    missing.extend(ra[i..].iter().cloned());
    added.extend(ca[j..].iter().cloned());
    let mut counts: BTreeMap<(String, String), [usize; 2]> = BTreeMap::new();
    for (k, list) in [&ra, &ca].into_iter().enumerate() {
        for e in list {
            counts
                .entry((e.kind.clone(), e.contact.clone()))
                .or_default()[k] += 1;
        }
    }
    let summary = summary_diffs(reference, candidate, tol);
    let first_difference = first_difference(&moved, &missing, &added, &velocities);
    let matches = moved.is_empty()
        && missing.is_empty()
        && added.is_empty()
        && velocities.is_empty()
        && summary.iter().all(|f| f.ok);
    Comparison {
        matches,
        tolerances: *tol,
        event_counts: [ra.len(), ca.len()],
        matched,
        counts: counts
            .into_iter()
            .map(|((kind, contact), [r, c])| KindCount {
                kind,
                contact,
                reference: r,
                candidate: c,
            })
            .collect(),
        first_difference,
        max_time_shift_s: max_shift,
        moved,
        missing,
        added,
        velocities,
        summary,
        samples: None,
    }
}

fn describe(e: &EventAt) -> String {
    let at = if e.contact.is_empty() {
        String::new()
    } else {
        format!(" at {}", e.contact)
    };
    format!("{}{at} at t = {:.9} s", e.kind, e.t_s)
}

/// The earliest difference among the event differences, in words.
fn first_difference(
    moved: &[Moved],
    missing: &[EventAt],
    added: &[EventAt],
    velocities: &[VelocityDiff],
) -> Option<String> {
    let mut all: Vec<(f64, String)> = Vec::new();
    all.extend(moved.iter().map(|m| {
        (
            m.reference.t_s,
            format!(
                "{} moved to {:.9} s (by {:+.3e} s)",
                describe(&m.reference),
                m.candidate_t_s,
                m.shift_s
            ),
        )
    }));
    all.extend(
        missing
            .iter()
            .map(|e| (e.t_s, format!("{} is missing", describe(e)))),
    );
    all.extend(
        added
            .iter()
            .map(|e| (e.t_s, format!("{} was added", describe(e)))),
    );
    all.extend(velocities.iter().map(|v| {
        (
            v.event.t_s,
            format!(
                "{}: {} = {:e} m/s, reference {:e} m/s",
                describe(&v.event),
                v.field,
                v.candidate,
                v.reference
            ),
        )
    }));
    all.into_iter()
        .min_by(|a, b| a.0.total_cmp(&b.0))
        .map(|(_, s)| s)
}
