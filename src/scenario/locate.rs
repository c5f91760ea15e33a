//! Finds the line and column of a dotted key in TOML source text, for error messages.
//!
//! A line scanner, not a parser: it follows `[table]` and `[[array]]` headers and
//! `key = value` lines (keys may be dotted or quoted). Inline tables are not followed; the
//! caller then reports the file without a position.

/// 1-based (line, column) of `key` (dotted, relative to the document root or, with
/// `case = Some(i)`, to the i-th `[[cases]]` table; the i-th table of an array of tables is
/// `array[i]`, e.g. `population.vary[1].sd`).
pub fn locate_key(text: &str, key: &str, case: Option<usize>) -> Option<(usize, usize)> {
    let mut header: Vec<String> = Vec::new();
    let mut case_index: Option<usize> = None;
    let mut seen_cases = 0usize;
    let mut arrays: Vec<String> = Vec::new();
    for (n, raw) in text.lines().enumerate() {
        let line = strip_comment(raw);
        let t = line.trim();
        if t.is_empty() {
            continue;
        }
        if let Some(h) = t.strip_prefix("[[").and_then(|s| s.strip_suffix("]]")) {
            let parts = split_key(h);
            if parts.len() == 1 && parts[0] == "cases" {
                case_index = Some(seen_cases);
                seen_cases += 1;
                header = Vec::new();
            } else {
                // The i-th table of an array is `array[i]`, as serde's paths name it.
                let name = parts.join(".");
                let i = arrays.iter().filter(|a| **a == name).count();
                arrays.push(name);
                header = parts;
                if let Some(last) = header.last_mut() {
                    *last = format!("{last}[{i}]");
                }
                if case_index == case && header.join(".") == key {
                    let col = raw.len() - raw.trim_start().len() + 1;
                    return Some((n + 1, col));
                }
            }
            continue;
        }
        if let Some(h) = t.strip_prefix('[').and_then(|s| s.strip_suffix(']')) {
            let parts = split_key(h);
            if case_index.is_some() && parts.first().map(String::as_str) == Some("cases") {
                header = parts[1..].to_vec();
            } else {
                case_index = None;
                header = parts;
            }
            continue;
        }
        let Some(eq) = t.find('=') else { continue };
        if case_index != case {
            continue;
        }
        let mut path = header.clone();
        path.extend(split_key(&t[..eq]));
        if path.join(".") == key {
            let col = raw.len() - raw.trim_start().len() + 1;
            return Some((n + 1, col));
        }
    }
    None
}

fn strip_comment(line: &str) -> &str {
    let mut in_str: Option<char> = None;
    for (i, c) in line.char_indices() {
        match (in_str, c) {
            (None, '#') => return &line[..i],
            (None, '"') | (None, '\'') => in_str = Some(c),
            (Some(q), c) if c == q => in_str = None,
            _ => {}
        }
    }
    line
}

fn split_key(k: &str) -> Vec<String> {
    k.split('.')
        .map(|p| p.trim().trim_matches('"').trim_matches('\'').to_string())
        .filter(|p| !p.is_empty())
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    const DOC: &str = r#"preload_n = 1e-3 # base
[ear]
m_mi_kg = 1
[[cases]]
label = "a"
ear.m_s_kg = 2
[[cases]]
label = "b"
  preload_n = 3
[cases.suspension]
stiffness_n_per_m = 4
"#;

    #[test]
    fn finds_base_and_case_keys() {
        assert_eq!(locate_key(DOC, "preload_n", None), Some((1, 1)));
        assert_eq!(locate_key(DOC, "ear.m_mi_kg", None), Some((3, 1)));
        assert_eq!(locate_key(DOC, "ear.m_s_kg", Some(0)), Some((6, 1)));
        assert_eq!(locate_key(DOC, "preload_n", Some(1)), Some((9, 3)));
        assert_eq!(
            locate_key(DOC, "suspension.stiffness_n_per_m", Some(1)),
            Some((11, 1))
        );
        assert_eq!(locate_key(DOC, "ear.m_s_kg", None), None);
    }

    #[test]
    fn finds_keys_in_arrays_of_tables_by_index() {
        let doc = "[[population.vary]]\nkey = \"a\"\n[[population.vary]]\nkey = \"b\"\n  sd = 2\n";
        assert_eq!(
            locate_key(doc, "population.vary[0].key", None),
            Some((2, 1))
        );
        assert_eq!(locate_key(doc, "population.vary[1].sd", None), Some((5, 3)));
        assert_eq!(locate_key(doc, "population.vary[1]", None), Some((3, 1)));
        assert_eq!(locate_key(doc, "population.vary[2].sd", None), None);
    }
}
