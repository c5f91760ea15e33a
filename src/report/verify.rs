//! Reports of `rwsim verify` and `rwsim diff`: readable text, and JUnit XML (one test case per
//! reference, a `failure` element for a difference, an `error` element for a reference that
//! could not be used), which GitLab, GitHub Actions and Jenkins display.

use crate::analysis::verify::Verdict;
use crate::record::compare::EventAt;
use crate::report::terminal::si;

/// At most this many moved, missing or added events are listed per reference.
const LIST_AT_MOST: usize = 10;

fn event(e: &EventAt) -> String {
    let at = if e.contact.is_empty() {
        String::new()
    } else {
        format!(" {}", e.contact)
    };
    format!("{}{at} at {:.9} s", e.kind, e.t_s)
}

fn list<T>(s: &mut String, title: &str, items: &[T], line: impl Fn(&T) -> String) {
    if items.is_empty() {
        return;
    }
    s.push_str(&format!("  {title}: {}\n", items.len()));
    for it in items.iter().take(LIST_AT_MOST) {
        s.push_str(&format!("    {}\n", line(it)));
    }
    if items.len() > LIST_AT_MOST {
        s.push_str(&format!("    ... ({} more)\n", items.len() - LIST_AT_MOST));
    }
}

/// At most this many changed summary fields are listed (all with `verbose`).
const CHANGES_AT_MOST: usize = 12;

/// The readable report of one verdict, in the order a person asks: what changed in the input,
/// what changed in the results (the summary, largest relative change first, with units), then
/// the events, counted and summarized; `verbose` lists every moved event and velocity.
pub fn verdict_text(v: &Verdict, verbose: bool) -> String {
    let c = &v.comparison;
    let mut s = format!(
        "{}: {}\n",
        v.reference,
        if c.matches { "MATCHES" } else { "DIFFERS" }
    );
    s.push_str(&format!("  compared with {}\n", v.candidate));
    for n in &v.notes {
        s.push_str(&format!("  note: {n}\n"));
    }
    inputs_text(&mut s, v);
    changes_text(&mut s, v, verbose);
    events_text(&mut s, c, verbose);
    tolerances_text(&mut s, c);
    s
}

/// The scenario keys that differ, with their units.
fn inputs_text(s: &mut String, v: &Verdict) {
    if !v.inputs.is_empty() {
        s.push_str(&format!("  input: {} key(s) differ\n", v.inputs.len()));
        for i in &v.inputs {
            let unit = match i.unit.as_str() {
                "" | "-" => String::new(),
                u => format!(" [{u}]"),
            };
            s.push_str(&format!(
                "    {}{unit}: {} -> {}\n",
                i.key, i.reference, i.candidate
            ));
        }
    }
}

/// The summary numbers that changed, the largest relative change first (all with `verbose`).
fn changes_text(s: &mut String, v: &Verdict, verbose: bool) {
    if !v.changes.is_empty() {
        let shown = if verbose {
            v.changes.len()
        } else {
            CHANGES_AT_MOST
        };
        s.push_str(&format!(
            "  summary: {} number(s) changed, largest relative change first\n",
            v.changes.len()
        ));
        for ch in v.changes.iter().take(shown) {
            s.push_str(&format!(
                "    {:<32} {} -> {} ({})\n",
                field_label(&ch.field),
                si(ch.reference, &ch.unit),
                si(ch.candidate, &ch.unit),
                change_text(ch.reference, ch.candidate, &ch.unit)
            ));
        }
        if v.changes.len() > shown {
            s.push_str(&format!(
                "    ... ({} more; --verbose lists them)\n",
                v.changes.len() - shown
            ));
        }
    }
}

/// The events: counts, the first difference, moved (summarized unless `verbose`), missing,
/// added, velocities.
fn events_text(s: &mut String, c: &crate::record::compare::Comparison, verbose: bool) {
    let t = &c.tolerances;
    s.push_str(&format!(
        "  tolerances: event times {}, velocities {:.0e} relative, summary {:.0e} relative\n",
        si(t.time_s, "s"),
        t.velocity_rel,
        t.summary_rel
    ));
    s.push_str(&format!(
        "  events: {} in the reference, {} now, {} matched; largest time shift {}\n",
        c.event_counts[0],
        c.event_counts[1],
        c.matched,
        si(c.max_time_shift_s, "s")
    ));
    if let Some(d) = &c.first_difference {
        s.push_str(&format!("  first difference: {d}\n"));
    }
    for k in c.counts.iter().filter(|k| k.reference != k.candidate) {
        s.push_str(&format!(
            "  count of {} {}: {} in the reference, {} now\n",
            k.kind, k.contact, k.reference, k.candidate
        ));
    }
    if verbose {
        list(s, "moved", &c.moved, |m| {
            format!(
                "{} -> {:.9} s ({})",
                event(&m.reference),
                m.candidate_t_s,
                si(m.shift_s, "s")
            )
        });
    } else if !c.moved.is_empty() {
        let mut shifts: Vec<f64> = c.moved.iter().map(|m| m.shift_s).collect();
        shifts.sort_by(f64::total_cmp);
        s.push_str(&format!(
            "  moved: {} events, shifts from {} to {} (median {}); --verbose lists them\n",
            shifts.len(),
            si(shifts[0], "s"),
            si(shifts[shifts.len() - 1], "s"),
            si(shifts[shifts.len() / 2], "s")
        ));
    }
    list(s, "missing", &c.missing, event);
    list(s, "added", &c.added, event);
    if verbose {
        list(s, "velocities", &c.velocities, |d| {
            format!(
                "{} {}: {} now, reference {}",
                event(&d.event),
                d.field,
                si(d.candidate, "m/s"),
                si(d.reference, "m/s")
            )
        });
    } else if let Some(worst) = c.velocities.iter().max_by(|a, b| {
        relative(a.reference, a.candidate).total_cmp(&relative(b.reference, b.candidate))
    }) {
        s.push_str(&format!(
            "  velocities: {} differ beyond {:.0e}; the largest, {:+.2} %, {} of {}; --verbose lists them\n",
            c.velocities.len(),
            t.velocity_rel,
            relative_percent(worst.reference, worst.candidate),
            worst.field,
            event(&worst.event)
        ));
    }
}

/// The checked summary fields beyond their tolerance, and the samples.
fn tolerances_text(s: &mut String, c: &crate::record::compare::Comparison) {
    let t = &c.tolerances;
    // The checked summary fields beyond their tolerance (their values are listed above).
    let beyond: Vec<String> = c
        .summary
        .iter()
        .filter(|f| !f.ok)
        .map(|f| match (f.reference, f.candidate) {
            (Some(_), Some(_)) => format!(
                "{} (tolerance {})",
                f.field,
                si(f.tolerance, crate::analysis::verify::unit_of(&f.field))
            ),
            (None, _) => format!("{} (absent in the reference)", f.field),
            (_, None) => format!("{} (absent now)", f.field),
        })
        .collect();
    if !beyond.is_empty() {
        s.push_str(&format!("  beyond tolerance: {}\n", beyond.join(", ")));
    }
    if let Some(samples) = &c.samples {
        let worst = samples.iter().filter(|d| !d.ok).count();
        s.push_str(&format!(
            "  samples: {} fields compared, {worst} beyond {:.0e} of their range\n",
            samples.len(),
            t.samples_rel
        ));
        for d in samples.iter().filter(|d| !d.ok).take(LIST_AT_MOST) {
            // A count of samples (at times the other lacks, not a finite number in one) is
            // said by its field's text alone.
            if d.max_abs_reference == 0.0 && d.field.contains(" samples ") {
                s.push_str(&format!("    {} {}\n", d.topic, d.field));
                continue;
            }
            let unit = crate::analysis::verify::unit_of(&d.field);
            s.push_str(&format!(
                "    {} {}: largest deviation {} (largest value {})\n",
                d.topic,
                d.field,
                si(d.max_deviation, unit),
                si(d.max_abs_reference, unit)
            ));
        }
    }
}

/// |b - a| / max(|a|, |b|) (0 for two zeros).
fn relative(a: f64, b: f64) -> f64 {
    let m = a.abs().max(b.abs());
    if m == 0.0 {
        0.0
    } else {
        (b - a).abs() / m
    }
}

/// A summary field as the report names it: an element of `harmonics_db` with the harmonic it
/// is (the list holds harmonics 2 to 10).
fn field_label(field: &str) -> String {
    let harmonic = field
        .strip_prefix("harmonics_db[")
        .and_then(|r| r.strip_suffix(']'))
        .and_then(|i| i.parse::<usize>().ok());
    match harmonic {
        Some(i) => format!("{field} (harmonic {})", i + 2),
        None => field.to_string(),
    }
}

/// How much a number changed, in the way that means something for its unit: a level in dB
/// by its difference in dB (a ratio of logarithms means nothing), a percentage by its
/// difference in percentage points, anything else relative to the reference.
fn change_text(a: f64, b: f64, unit: &str) -> String {
    match unit {
        "dB" | "dB SPL" => format!("{:+.3} dB", b - a),
        "%" => format!("{:+.3} percentage points", b - a),
        _ => format!("{:+.2} %", relative_percent(a, b)),
    }
}

/// (b - a) / |a| in per cent (100 % where a is 0 and b is not).
fn relative_percent(a: f64, b: f64) -> f64 {
    if a == 0.0 {
        if b == 0.0 {
            0.0
        } else {
            100.0f64.copysign(b)
        }
    } else {
        100.0 * (b - a) / a.abs()
    }
}

/// Escapes text for XML attributes and content.
fn xml(text: &str) -> String {
    text.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// One reference's outcome for JUnit: a verdict, or why the reference could not be used.
pub enum JunitCase<'a> {
    /// Compared.
    Verdict(&'a Verdict),
    /// Not comparable (file, reason).
    Error(&'a str, &'a str),
}

/// JUnit XML of a verification: one `testcase` per reference.
pub fn junit(outcomes: &[JunitCase], seconds: &[f64]) -> String {
    let failures = outcomes
        .iter()
        .filter(|o| matches!(o, JunitCase::Verdict(v) if !v.comparison.matches))
        .count();
    let errors = outcomes
        .iter()
        .filter(|o| matches!(o, JunitCase::Error(..)))
        .count();
    let total: f64 = seconds.iter().sum();
    let mut s = format!(
        "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<testsuites name=\"rwsim verify\" tests=\"{}\" failures=\"{failures}\" errors=\"{errors}\" time=\"{total:.3}\">\n  <testsuite name=\"rwsim verify\" tests=\"{}\" failures=\"{failures}\" errors=\"{errors}\" time=\"{total:.3}\">\n",
        outcomes.len(),
        outcomes.len()
    );
    for (o, t) in outcomes.iter().zip(seconds) {
        let name = match o {
            JunitCase::Verdict(v) => v.reference.as_str(),
            JunitCase::Error(f, _) => f,
        };
        s.push_str(&format!(
            "    <testcase classname=\"rwsim.verify\" name=\"{}\" time=\"{t:.3}\"",
            xml(name)
        ));
        match o {
            JunitCase::Verdict(v) if v.comparison.matches => s.push_str("/>\n"),
            JunitCase::Verdict(v) => {
                let first = v
                    .comparison
                    .first_difference
                    .clone()
                    .unwrap_or_else(|| "summary or samples differ".into());
                s.push_str(&format!(
                    ">\n      <failure message=\"{}\" type=\"difference\">{}</failure>\n    </testcase>\n",
                    xml(&first),
                    xml(&verdict_text(v, false))
                ));
            }
            JunitCase::Error(_, why) => s.push_str(&format!(
                ">\n      <error message=\"{}\" type=\"unusable reference\"/>\n    </testcase>\n",
                xml(why)
            )),
        }
    }
    s.push_str("  </testsuite>\n</testsuites>\n");
    s
}
