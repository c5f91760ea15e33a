//! Reports of `rwsim verify` and `rwsim diff`: readable text, and JUnit XML (one test case per
//! reference, a `failure` element for a difference, an `error` element for a reference that
//! could not be used), which GitLab, GitHub Actions and Jenkins display.

use crate::analysis::verify::Verdict;
use crate::record::compare::EventAt;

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

/// The readable report of one verdict.
pub fn verdict_text(v: &Verdict) -> String {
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
    let t = &c.tolerances;
    s.push_str(&format!(
        "  tolerances: event times {:.1e} s, velocities {:.0e} relative, summary {:.0e} relative\n",
        t.time_s, t.velocity_rel, t.summary_rel
    ));
    s.push_str(&format!(
        "  events: {} in the reference, {} now, {} matched; largest time shift {:.3e} s\n",
        c.event_counts[0], c.event_counts[1], c.matched, c.max_time_shift_s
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
    list(&mut s, "moved", &c.moved, |m| {
        format!(
            "{} -> {:.9} s ({:+.3e} s)",
            event(&m.reference),
            m.candidate_t_s,
            m.shift_s
        )
    });
    list(&mut s, "missing", &c.missing, event);
    list(&mut s, "added", &c.added, event);
    list(&mut s, "velocities", &c.velocities, |d| {
        format!(
            "{} {}: {:e} m/s, reference {:e} m/s",
            event(&d.event),
            d.field,
            d.candidate,
            d.reference
        )
    });
    let opt = |x: Option<f64>| x.map_or("absent".to_string(), |x| format!("{x:e}"));
    for f in c.summary.iter().filter(|f| !f.ok) {
        s.push_str(&format!(
            "  summary {}: {} now, reference {} (tolerance {:e})\n",
            f.field,
            opt(f.candidate),
            opt(f.reference),
            f.tolerance
        ));
    }
    if let Some(samples) = &c.samples {
        let worst = samples.iter().filter(|d| !d.ok).count();
        s.push_str(&format!(
            "  samples: {} fields compared, {worst} beyond {:.0e} of their range\n",
            samples.len(),
            t.samples_rel
        ));
        for d in samples.iter().filter(|d| !d.ok).take(LIST_AT_MOST) {
            s.push_str(&format!(
                "    {} {}: largest deviation {:e} (largest value {:e})\n",
                d.topic, d.field, d.max_deviation, d.max_abs_reference
            ));
        }
    }
    s
}

/// Escapes text for XML attributes and content.
fn xml(text: &str) -> String {
    text.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// One reference's outcome for JUnit: a verdict, or why the reference could not be used.
pub enum Outcome<'a> {
    /// Compared.
    Verdict(&'a Verdict),
    /// Not comparable (file, reason).
    Error(&'a str, &'a str),
}

/// JUnit XML of a verification: one `testcase` per reference.
pub fn junit(outcomes: &[Outcome], seconds: &[f64]) -> String {
    let failures = outcomes
        .iter()
        .filter(|o| matches!(o, Outcome::Verdict(v) if !v.comparison.matches))
        .count();
    let errors = outcomes
        .iter()
        .filter(|o| matches!(o, Outcome::Error(..)))
        .count();
    let total: f64 = seconds.iter().sum();
    let mut s = format!(
        "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<testsuites name=\"rwsim verify\" tests=\"{}\" failures=\"{failures}\" errors=\"{errors}\" time=\"{total:.3}\">\n  <testsuite name=\"rwsim verify\" tests=\"{}\" failures=\"{failures}\" errors=\"{errors}\" time=\"{total:.3}\">\n",
        outcomes.len(),
        outcomes.len()
    );
    for (o, t) in outcomes.iter().zip(seconds) {
        let name = match o {
            Outcome::Verdict(v) => v.reference.as_str(),
            Outcome::Error(f, _) => f,
        };
        s.push_str(&format!(
            "    <testcase classname=\"rwsim.verify\" name=\"{}\" time=\"{t:.3}\"",
            xml(name)
        ));
        match o {
            Outcome::Verdict(v) if v.comparison.matches => s.push_str("/>\n"),
            Outcome::Verdict(v) => {
                let first = v
                    .comparison
                    .first_difference
                    .clone()
                    .unwrap_or_else(|| "summary or samples differ".into());
                s.push_str(&format!(
                    ">\n      <failure message=\"{}\" type=\"difference\">{}</failure>\n    </testcase>\n",
                    xml(&first),
                    xml(&verdict_text(v))
                ));
            }
            Outcome::Error(_, why) => s.push_str(&format!(
                ">\n      <error message=\"{}\" type=\"unusable reference\"/>\n    </testcase>\n",
                xml(why)
            )),
        }
    }
    s.push_str("  </testsuite>\n</testsuites>\n");
    s
}
