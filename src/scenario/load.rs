//! Reading a scenario file: TOML syntax, the case list, `--set` overrides, deserialization with
//! key paths and validation.
//!
//! Precedence, lowest first: the built-in defaults (the reference calibration), the file's
//! top-level keys, the case's keys (deep-merged; dotted keys and sub-tables alike), then every
//! `--set key=value` (applied to every case).

use super::error::{Origin, ScenarioError};
use super::locate::locate_key;
use super::set_value::{parse_override, Override};
use super::source::Source;
use super::types::Scenario;
use super::validate::{validate, RuleViolation, Validated};
use crate::audio::SoundFiles;
use crate::interrupt::Interrupt;
use toml::{Table, Value};

/// One labelled case, validated.
#[derive(Debug, Clone, PartialEq)]
pub struct Case {
    /// Its position in the file (0-based), stable across runs and shards.
    pub index: usize,
    /// Its label.
    pub label: String,
    /// The merged scenario.
    pub scenario: Scenario,
    /// The validated model and grid.
    pub validated: Validated,
}

/// A loaded scenario file.
#[derive(Debug, Clone, PartialEq)]
pub struct ScenarioSet {
    /// File name as given (`<built-in>` for a built-in scenario).
    pub file: String,
    /// Source text.
    pub text: String,
    /// The cases in file order (one, labelled by `label` or "default", when there are none).
    pub cases: Vec<Case>,
    /// The `--set key=value` arguments applied to every case, as given (recordings store
    /// them, so that `rwsim verify` can rerun a recording as it was made).
    pub overrides: Vec<String>,
    /// The text as read, for [`ScenarioSet::case_with`].
    document: std::sync::Arc<Document>,
}

/// A scenario's text read once: the top-level table, the cases' tables and labels, the parsed
/// `--set` arguments and where its sound files are read.
#[derive(Debug, Clone, PartialEq)]
struct Document {
    base: Table,
    cases: Vec<(String, Table)>,
    has_cases: bool,
    overrides: Vec<Override>,
    sounds: SoundFiles,
}

impl ScenarioSet {
    /// Case `index` (0-based) resolved again with the typed parameter set `extra` applied
    /// after the set's own `--set` arguments, from the document read once (not the text): an
    /// ear of a population, a calibration's trial, a design's suspension. Its errors are
    /// located and worded as a `--set` of the same values would be.
    pub fn case_with(&self, index: usize, extra: &[Override]) -> Result<Case, ScenarioError> {
        let d = &*self.document;
        let src = Source {
            file: &self.file,
            text: &self.text,
            sounds: &d.sounds,
        };
        let (label, case_table) = &d.cases[index];
        let mut all = d.overrides.clone();
        all.extend_from_slice(extra);
        let case_index = d.has_cases.then_some(index);
        let (scenario, validated) =
            resolve_case(&src, &d.base, case_table, label, case_index, &all)?;
        Ok(Case {
            index,
            label: label.clone(),
            scenario,
            validated,
        })
    }
}

/// Reads and validates a scenario file.
pub fn load_file(path: &std::path::Path, sets: &[String]) -> Result<ScenarioSet, ScenarioError> {
    let file = path.display().to_string();
    let text = crate::files::read_input_text(path, crate::files::MAX_TEXT_BYTES).map_err(|e| {
        ScenarioError::Io {
            file: file.clone(),
            message: e.message,
        }
    })?;
    // An empty file ran the default case silently, as if it were meant.
    if text
        .lines()
        .all(|l| l.trim().is_empty() || l.trim_start().starts_with('#'))
    {
        return Err(ScenarioError::Parse {
            origin: Box::new(super::Origin {
                file,
                line_col: None,
                case: None,
                set_arg: None,
            }),
            key: None,
            message: "holds no key (it is empty or only comments): a scenario states at least one key; for the built-in default case run `rwsim run` without a file, and `rwsim defaults` prints every key".into(),
        });
    }
    load_str(&file, &text, sets)
}

/// Validates scenario text; `file` names it in errors. Sound files are read relative to
/// `file`'s folder.
///
/// # Example
/// A scenario states only what differs from the reference calibration; `--set` arguments
/// come last, and a value out of its key's range is refused naming the file, line and key.
/// ```
/// let text = "configuration = \"implanted\"\npreload_n = 1e-3\n";
/// let set = rwsim::scenario::load_str("ear.toml", text, &["preload_n=5e-3".to_string()])?;
/// assert_eq!(set.cases[0].validated.model.preload_n, Some(5e-3));
///
/// let bad = rwsim::scenario::load_str("ear.toml", "preload_n = -1.0\n", &[]).unwrap_err();
/// assert!(bad.to_string().starts_with("ear.toml:1:1: key `preload_n` = -1"));
/// # Ok::<(), rwsim::scenario::ScenarioError>(())
/// ```
pub fn load_str(file: &str, text: &str, sets: &[String]) -> Result<ScenarioSet, ScenarioError> {
    load_str_with(file, text, sets, &files_beside(file))
}

/// Where the sound files of the scenario `file` are read: its folder (the working folder for
/// a built-in scenario, `<...>`).
pub fn files_beside(file: &str) -> SoundFiles {
    let folder = if file.starts_with('<') {
        std::path::PathBuf::from(".")
    } else {
        std::path::Path::new(file).parent().map_or_else(
            || std::path::PathBuf::from("."),
            std::path::Path::to_path_buf,
        )
    };
    SoundFiles::Folder(folder)
}

/// [`load_str`] with the sound files taken from `sounds` (for a recording's rerun: only its
/// attachments).
pub fn load_str_with(
    file: &str,
    text: &str,
    sets: &[String],
    sounds: &SoundFiles,
) -> Result<ScenarioSet, ScenarioError> {
    load_str_interruptible(file, text, sets, sounds, Interrupt::NEVER)
}

/// [`load_str_with`], stopped by `interrupt` when it is raised (checked before each case):
/// [`ScenarioError::Interrupted`] then.
pub fn load_str_interruptible(
    file: &str,
    text: &str,
    sets: &[String],
    sounds: &SoundFiles,
    interrupt: Interrupt<'_>,
) -> Result<ScenarioSet, ScenarioError> {
    let overrides = sets
        .iter()
        .map(|s| parse_override(s))
        .collect::<Result<Vec<_>, _>>()?;
    let src = Source { file, text, sounds };
    let mut base: Table = toml::from_str(text).map_err(|e| ScenarioError::Parse {
        origin: Box::new(src.origin(e.span().map(|s| line_col(text, s.start)))),
        key: None,
        message: e.message().trim().to_string(),
    })?;
    if let Some(key) = control_characters(&base, "") {
        let at = locate_key(text, &key, None);
        return Err(src.error(
            at,
            &key,
            "a text with a control character (an escape sequence?): text keys hold printable characters, tabs and newlines".into(),
        ));
    }
    let top_label = match base.remove("label") {
        None => "default".to_string(),
        Some(Value::String(s)) => s,
        Some(v) => {
            return Err(src.error(
                locate_key(text, "label", None),
                "label",
                format!("expected a string, found {}", v.type_str()),
            ))
        }
    };
    // Whether the file has a case list: then errors name the case they occur in.
    let has_cases = base.contains_key("cases");
    let raw_cases: Vec<(String, Table)> = match base.remove("cases") {
        None => vec![(top_label, Table::new())],
        Some(v) => case_list(&src, v)?,
    };
    let mut cases = Vec::with_capacity(raw_cases.len());
    for (i, (label, case_table)) in raw_cases.iter().enumerate() {
        if interrupt.raised() {
            return Err(ScenarioError::Interrupted);
        }
        let case_index = has_cases.then_some(i);
        let (scenario, validated) =
            resolve_case(&src, &base, case_table, label, case_index, &overrides)?;
        cases.push(Case {
            index: cases.len(),
            label: label.clone(),
            scenario,
            validated,
        });
    }
    Ok(ScenarioSet {
        file: file.to_string(),
        text: text.to_string(),
        cases,
        overrides: sets.to_vec(),
        document: std::sync::Arc::new(Document {
            base,
            cases: raw_cases,
            has_cases,
            overrides,
            sounds: sounds.clone(),
        }),
    })
}

/// The first key (dotted; a list's element as `key[i]`) whose text holds a control character
/// other than tab and newline, or whose name does: such text would reach a terminal raw in
/// every table that prints it.
fn control_characters(t: &Table, prefix: &str) -> Option<String> {
    fn bad(s: &str) -> bool {
        s.chars().any(|c| c.is_control() && c != '\n' && c != '\t')
    }
    fn in_table(t: &Table, prefix: &str) -> Option<String> {
        t.iter().find_map(|(k, x)| {
            let key = if prefix.is_empty() {
                k.clone()
            } else {
                format!("{prefix}.{k}")
            };
            if bad(k) {
                Some(key)
            } else {
                in_value(x, &key)
            }
        })
    }
    fn in_value(v: &Value, key: &str) -> Option<String> {
        match v {
            Value::String(s) if bad(s) => Some(key.to_string()),
            Value::Table(t) => in_table(t, key),
            Value::Array(items) => items
                .iter()
                .enumerate()
                .find_map(|(i, x)| in_value(x, &format!("{key}[{i}]"))),
            _ => None,
        }
    }
    in_table(t, prefix)
}

/// The `[[cases]]` list: (label, table) per case; labels non-empty and distinct, no nesting.
fn case_list(src: &Source, v: Value) -> Result<Vec<(String, Table)>, ScenarioError> {
    let Value::Array(items) = v else {
        return Err(src.error(
            locate_key(src.text, "cases", None),
            "cases",
            format!(
                "expected an array of tables ([[cases]]), found {}",
                v.type_str()
            ),
        ));
    };
    let mut out: Vec<(String, Table)> = Vec::new();
    // Each case's header line, and the file names taken so far, found once (a file of 16 000
    // cases took 16 s when each case searched the text and the labels before it).
    let headers = case_lines(src.text);
    let mut slugs = std::collections::HashMap::new();
    for (i, item) in items.into_iter().enumerate() {
        let at = headers.get(i).copied();
        let Value::Table(mut t) = item else {
            return Err(src.error(
                at,
                &format!("cases[{i}]"),
                "each case must be a table ([[cases]]) with a label".into(),
            ));
        };
        let label = match t.remove("label") {
            Some(Value::String(s)) if !s.trim().is_empty() => s,
            _ => {
                return Err(src.error(
                    at,
                    &format!("cases[{i}].label"),
                    "each case needs a non-empty string label".into(),
                ))
            }
        };
        // Equal labels have equal file names: one map of the names taken finds both.
        let slug = label_slug(&label);
        if let Some(other) = slugs.get(&slug) {
            let message = if *other == label {
                format!("the label \"{label}\" is used twice; labels name recordings and columns, so they must differ")
            } else {
                format!("the labels \"{other}\" and \"{label}\" give the same file name (\"{slug}\"): recordings are named by label, so labels must differ in more than case and punctuation")
            };
            return Err(src.error(at, &format!("cases[{i}].label"), message));
        }
        if t.contains_key("cases") {
            return Err(src.error(
                at,
                &format!("cases[{i}].cases"),
                "cases cannot be nested".into(),
            ));
        }
        slugs.insert(slug, label.clone());
        out.push((label, t));
    }
    if out.is_empty() {
        return Err(src.error(
            locate_key(src.text, "cases", None),
            "cases",
            "the case list is empty; remove it or add [[cases]] tables".into(),
        ));
    }
    Ok(out)
}

/// One case: the file's top level, the case's keys and the overrides merged, deserialized and
/// validated; errors say where each key's value came from.
fn resolve_case(
    src: &Source,
    base: &Table,
    case_table: &Table,
    label: &str,
    case_index: Option<usize>,
    overrides: &[Override],
) -> Result<(Scenario, Validated), ScenarioError> {
    let merged = super::layers::layered(src, base, case_table, label, overrides)?;
    let origin_of = |key: &str| origin_of(src, label, case_index, overrides, key);
    let mut contradictions = super::layers::contradictory_keys(&merged);
    let scenario: Scenario =
        serde_path_to_error::deserialize(Value::Table(merged)).map_err(|e| {
            let path = e.path().to_string();
            let message = super::suggest::with_suggestion(e.inner().message().trim());
            let key = full_key(&path, &message);
            // An unknown table named by a --set key (`no.such.key`): the whole key, from the
            // argument that gave it.
            let key = overrides
                .iter()
                .rev()
                .map(|o| o.key.join("."))
                .find(|k| k.starts_with(&format!("{key}.")))
                .unwrap_or(key);
            ScenarioError::Parse {
                origin: Box::new(origin_of(&key)),
                key: Some(key),
                message,
            }
        })?;
    let located = |vs: Vec<RuleViolation>| {
        ScenarioError::Invalid(
            vs.into_iter()
                .map(|v| {
                    let origin = origin_of(&v.key);
                    v.located(origin)
                })
                .collect(),
        )
    };
    let mut validated = match validate(&scenario) {
        Ok(v) if contradictions.is_empty() => Ok(v),
        Ok(_) => Err(contradictions),
        Err(mut vs) => {
            vs.append(&mut contradictions);
            Err(vs)
        }
    }
    .map_err(located)?;
    if scenario.excitation.kind == crate::scenario::types::ExcitationKind::Audio {
        let sound =
            super::sound::load_sound(src.sounds, &scenario).map_err(|v| located(vec![v]))?;
        validated.sound = Some(std::sync::Arc::new(sound));
    }
    Ok((scenario, validated))
}

/// Where a key's value came from: the last --set that gave it, else the case, else the file's
/// top level. A list element (`rwm.c1_n_per_m[2]`) is located by its list's key, a table of an
/// array (`population.vary[0].sd`) by its own, or where it is missing by the table's header.
fn origin_of(
    src: &Source,
    label: &str,
    case_index: Option<usize>,
    overrides: &[Override],
    full: &str,
) -> Origin {
    let key = full.split('[').next().unwrap_or(full);
    if let Some(o) = overrides.iter().rev().find(|o| o.key.join(".") == key) {
        return Origin {
            file: src.file.to_string(),
            line_col: None,
            case: Some(label.to_string()),
            set_arg: Some(o.arg.clone()),
        };
    }
    let find = |k: &str| {
        case_index
            .and_then(|ci| locate_key(src.text, k, Some(ci)))
            .or_else(|| locate_key(src.text, k, None))
    };
    let table = full
        .rsplit_once('.')
        .map(|(t, _)| t)
        .filter(|t| t.ends_with(']'));
    let lc = find(full)
        .or_else(|| table.and_then(find))
        .or_else(|| find(key))
        .or_else(|| case_index.and_then(|ci| case_line(src.text, ci)));
    Origin {
        file: src.file.to_string(),
        line_col: lc,
        case: case_index.map(|_| label.to_string()),
        set_arg: None,
    }
}

/// A label as it appears in file names: ASCII letters and digits in lower case, everything
/// else `_` (recordings of several cases are named `<stem>-<slug>.mcap`).
pub fn label_slug(label: &str) -> String {
    label
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() {
                c.to_ascii_lowercase()
            } else {
                '_'
            }
        })
        .collect()
}

/// The dotted key an error is about: serde's path, plus the field named by an
/// "unknown field `x`" message.
fn full_key(path: &str, message: &str) -> String {
    let base = if path == "." {
        String::new()
    } else {
        path.to_string()
    };
    if let Some(rest) = message.strip_prefix("unknown field `") {
        if let Some(name) = rest.split('`').next() {
            if base.is_empty() {
                return name.to_string();
            }
            if base.rsplit('.').next() == Some(name) {
                return base;
            }
            return format!("{base}.{name}");
        }
    }
    base
}

/// 1-based line and column of a byte offset.
fn line_col(text: &str, offset: usize) -> (usize, usize) {
    let before = &text[..offset.min(text.len())];
    let line = before.matches('\n').count() + 1;
    let col = before.len() - before.rfind('\n').map(|i| i + 1).unwrap_or(0) + 1;
    (line, col)
}

/// Line of the i-th `[[cases]]` header.
fn case_line(text: &str, i: usize) -> Option<(usize, usize)> {
    case_headers(text).nth(i)
}

/// Every `[[cases]]` header's (line, column), 1-based, in order.
fn case_lines(text: &str) -> Vec<(usize, usize)> {
    case_headers(text).collect()
}

fn case_headers(text: &str) -> impl Iterator<Item = (usize, usize)> + '_ {
    text.lines()
        .enumerate()
        .filter(|(_, l)| l.trim_start().starts_with("[[cases]]"))
        .map(|(n, l)| (n + 1, l.len() - l.trim_start().len() + 1))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn length(text: &str, sets: &[&str]) -> Result<(f64, Option<f64>), ScenarioError> {
        let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
        let set = load_str("t.toml", text, &sets)?;
        let x = &set.cases[0].scenario.excitation;
        Ok((x.periods, x.duration_s))
    }

    #[test]
    fn a_case_resolved_again_with_typed_values_is_the_case_the_text_with_those_sets_gives() {
        // Two cases and a --set of the file's own: the typed path (the document read once)
        // against the loader reading the text again with the same values as --set.
        let text = "preload_n = 2e-3\n[[cases]]\nlabel = \"a\"\n[[cases]]\nlabel = \"b\"\nsuspension.stiffness_n_per_m = 30.0\n";
        let own = vec!["contact=layer".to_string()];
        let set = load_str("t.toml", text, &own).unwrap();
        for (index, key, v) in [(0, "preload_n", 3.5e-3), (1, "ear.m_mi_kg", 2.5e-5)] {
            let typed = set.case_with(index, &[Override::number(key, v)]).unwrap();
            let mut sets = own.clone();
            sets.push(format!("{key}={v:e}"));
            let reread = load_str("t.toml", text, &sets).unwrap();
            assert_eq!(typed, reread.cases[index]);
        }
        // A value out of range: the same error, located at the same --set (in the first
        // case, where the loader of the text stops).
        let bad = Override::number("ear.m_mi_kg", -1.0);
        let typed = set.case_with(0, &[bad]).unwrap_err().to_string();
        let reread = load_str(
            "t.toml",
            text,
            &["contact=layer".into(), "ear.m_mi_kg=-1e0".into()],
        )
        .unwrap_err()
        .to_string();
        assert_eq!(typed, reread);
        assert!(typed.contains("(from --set ear.m_mi_kg=-1e0)"), "{typed}");
    }

    #[test]
    fn a_later_layer_replaces_the_partner_of_a_sines_length_and_one_layer_may_not_give_both() {
        let file = "[excitation]\nperiods = 20\n";
        // --set duration_s replaces the file's periods (which fall back to the default).
        let (periods, d) = length(file, &["excitation.duration_s=0.05"]).unwrap();
        assert_eq!(d, Some(0.05));
        assert_eq!(
            periods,
            crate::scenario::types::ExcitationSpec::default().periods
        );
        // A case's periods replace the top level's duration.
        let cased =
            "[excitation]\nduration_s = 0.05\n[[cases]]\nlabel = \"a\"\nexcitation.periods = 7\n";
        assert_eq!(length(cased, &[]).unwrap(), (7.0, None));
        // Both in one layer: refused, naming the key.
        let both = "[excitation]\nperiods = 20\nduration_s = 0.05\n";
        let e = length(both, &[]).unwrap_err().to_string();
        assert!(
            e.contains("excitation.duration_s") && e.contains("one of the two"),
            "{e}"
        );
        let e = length("", &["excitation.periods=3", "excitation.duration_s=0.05"]);
        // Two --set in a row: the last one given wins, as for any key.
        assert_eq!(
            e.unwrap(),
            (
                crate::scenario::types::ExcitationSpec::default().periods,
                Some(0.05)
            )
        );
        // A chirp keeps its duration whatever periods say (they do not apply to it).
        let chirp = "[excitation]\nkind = \"chirp\"\nchirp_end_hz = 2000\nduration_s = 0.05\n";
        assert_eq!(
            length(chirp, &["excitation.periods=3"]).unwrap(),
            (3.0, Some(0.05))
        );
    }
}
