//! `--samples`: the sampled channels of two recordings compared field by field at equal
//! log times, the files streamed side by side ([`super::super::walk`]).

use super::{SampleDiff, Tolerances};
use std::collections::BTreeMap;

/// The channels whose samples `--samples` compares.
pub const SAMPLED_TOPICS: [&str; 2] = ["/state", "/contact"];

/// The sampled channels of a recording whose schema is not read (too large, recursive,
/// expanding past its bound, not decodable), each "channel TOPIC: why", from its schemas and
/// channels ([`crate::record::decode::Decoder::refused`]).
pub fn refused_sample_schemas(head: &crate::record::walk::Head) -> Vec<String> {
    crate::record::decode::Decoder::new(&head.schemas, &head.channels).refused(&SAMPLED_TOPICS)
}

/// One sample: its log time \[ns\] and its fields.
type Sample = (u64, serde_json::Map<String, serde_json::Value>);

/// One recording's samples on [`SAMPLED_TOPICS`], streamed in time order per channel. Of
/// samples at one log time, the last stands (a sample is held until a later time arrives).
struct SampleStream<R> {
    file: String,
    walk: crate::record::walk::Walker<R>,
    decoder: crate::record::decode::Decoder,
    /// Per sampled channel, the sample held.
    held: [Option<Sample>; 2],
    /// The last log time read \[ns\].
    now: u64,
    done: bool,
}

impl<R: std::io::Read> SampleStream<R> {
    /// The next sample that stands, as (channel index, sample), or `None` when none is left;
    /// an error where a channel's samples go back in time (they are paired by time).
    fn next(&mut self) -> Result<Option<(usize, Sample)>, (String, String)> {
        while !self.done {
            let Some((m, head)) = self.walk.next() else {
                self.done = true;
                break;
            };
            let Some(k) = SAMPLED_TOPICS
                .iter()
                .position(|t| *t == head.topic(m.channel))
            else {
                continue;
            };
            let t = m.log_time;
            self.now = t;
            // A message that does not decode is no sample (the other recording's sample at
            // its time is then unpaired).
            let Ok(serde_json::Value::Object(o)) =
                self.decoder.json_streamed(head, m.channel, m.data)
            else {
                continue;
            };
            match self.held[k].take() {
                Some((before, _)) if before > t => {
                    return Err((
                        self.file.clone(),
                        format!(
                            "its {} samples go back in time (log time {t} ns after {before} ns); --samples pairs samples by time",
                            SAMPLED_TOPICS[k]
                        ),
                    ))
                }
                Some((before, held)) if before < t => {
                    self.held[k] = Some((t, o));
                    return Ok(Some((k, (before, held))));
                }
                _ => self.held[k] = Some((t, o)),
            }
        }
        Ok(self
            .held
            .iter_mut()
            .enumerate()
            .find_map(|(k, h)| Some((k, h.take()?))))
    }
}

/// What the comparison of one channel's samples found so far.
#[derive(Default)]
struct ChannelDiff {
    /// Per field, the largest |reference - candidate| and the largest |reference|.
    fields: BTreeMap<String, (f64, f64)>,
    /// Values that are a number in one recording and not in the other (a non-finite double
    /// decodes as null): counted, never skipped.
    not_finite: BTreeMap<String, usize>,
    /// Samples at times the other recording lacks.
    unpaired: usize,
    /// Samples waiting for their pair, per recording (0: reference, 1: candidate).
    waiting: [std::collections::VecDeque<Sample>; 2],
}

impl ChannelDiff {
    /// Takes in a sample of recording `side`: paired with the other's at the same time, or
    /// held until the other recording gets past its time.
    fn add(&mut self, side: usize, (t, o): Sample) {
        let other = &mut self.waiting[1 - side];
        while other.front().is_some_and(|(u, _)| *u < t) {
            other.pop_front();
            self.unpaired += 1;
        }
        if other.front().is_some_and(|(u, _)| *u == t) {
            let (_, p) = other.pop_front().expect("a front");
            let (r, c) = if side == 0 { (&o, &p) } else { (&p, &o) };
            self.pair(r, c);
        } else {
            self.waiting[side].push_back((t, o));
        }
    }

    /// The fields of the reference sample `r` against the candidate's `c`.
    fn pair(
        &mut self,
        r: &serde_json::Map<String, serde_json::Value>,
        c: &serde_json::Map<String, serde_json::Value>,
    ) {
        for (k, v) in r {
            let (x, y) = (v.as_f64(), c.get(k).and_then(|w| w.as_f64()));
            let (Some(x), Some(y)) = (x, y) else {
                if x.is_some() != y.is_some() {
                    *self.not_finite.entry(k.clone()).or_default() += 1;
                }
                continue;
            };
            let e = self.fields.entry(k.clone()).or_default();
            e.0 = e.0.max((x - y).abs());
            e.1 = e.1.max(x.abs());
        }
    }

    /// The channel's result lines, every sample taken in.
    fn finish(mut self, topic: &str, tol: &Tolerances, out: &mut Vec<SampleDiff>) {
        self.unpaired += self.waiting[0].len() + self.waiting[1].len();
        for (field, n) in self.not_finite {
            out.push(SampleDiff {
                topic: topic.to_string(),
                field: format!("{field}: {n} samples not a finite number in one of the recordings"),
                max_deviation: n as f64,
                max_abs_reference: 0.0,
                ok: false,
            });
        }
        for (field, (dev, scale)) in self.fields {
            out.push(SampleDiff {
                topic: topic.to_string(),
                ok: dev <= tol.samples_rel * scale,
                field,
                max_deviation: dev,
                max_abs_reference: scale,
            });
        }
        if self.unpaired > 0 {
            out.push(SampleDiff {
                topic: topic.to_string(),
                field: format!(
                    "{} samples at times the other recording lacks",
                    self.unpaired
                ),
                max_deviation: self.unpaired as f64,
                max_abs_reference: 0.0,
                ok: false,
            });
        }
    }
}

/// The largest deviation of every numeric field of `/state` and `/contact` between samples
/// at the same time; a sample present in one recording only counts as a deviation of
/// infinity in a field `samples_at_other_times`. The two files are streamed side by side in
/// time order, so that only the samples waiting for their pair are held. Each recording comes
/// with its file's name; one whose sampled channels' schemas are not read
/// ([`refused_sample_schemas`]) or whose samples go back in time is an error (file, why).
pub fn compare_samples(
    (reference_file, reference): (&str, &std::path::Path),
    (candidate_file, candidate): (&str, &std::path::Path),
    tol: &Tolerances,
) -> Result<Vec<SampleDiff>, (String, String)> {
    let stream = |file: &str, path: &std::path::Path| {
        let walk =
            crate::record::walk::Walker::open(path).map_err(|e| (file.to_string(), e.message))?;
        Ok::<_, (String, String)>(SampleStream {
            file: file.to_string(),
            walk,
            decoder: crate::record::decode::Decoder::default(),
            held: [None, None],
            now: 0,
            done: false,
        })
    };
    let mut sides = [
        stream(reference_file, reference)?,
        stream(candidate_file, candidate)?,
    ];
    let mut diffs: [ChannelDiff; 2] = Default::default();
    let mut finished = [false, false];
    while let Some(side) = (0..2)
        .filter(|s| !finished[*s])
        .min_by_key(|s| sides[*s].now)
    {
        match sides[side].next()? {
            Some((k, sample)) => diffs[k].add(side, sample),
            None => finished[side] = true,
        }
    }
    for (side, s) in sides.iter().enumerate() {
        let refused = refused_sample_schemas(s.walk.head());
        if !refused.is_empty() {
            let file = [reference_file, candidate_file][side];
            return Err((file.to_string(), refused.join("; ")));
        }
    }
    let mut out = Vec::new();
    for (topic, d) in SAMPLED_TOPICS.iter().zip(diffs) {
        d.finish(topic, tol, &mut out);
    }
    Ok(out)
}
