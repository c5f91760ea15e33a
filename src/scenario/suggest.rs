//! The nearest valid key for a misspelt one, in serde's "unknown field" message.

/// serde's "unknown field `x`, expected one of `a`, `b`, ..." (or "expected `a` or `b`") with
/// the nearest field suggested where one is close: at most a third of its letters (at least
/// one) inserted, removed or replaced ("did you mean `frequency_hz`?").
pub(super) fn with_suggestion(message: &str) -> String {
    let Some(rest) = message.strip_prefix("unknown field `") else {
        return message.to_string();
    };
    let Some((name, expected)) = rest.split_once('`') else {
        return message.to_string();
    };
    match nearest(name, expected.split('`').skip(1).step_by(2)) {
        Some(c) => format!("{message}; did you mean `{c}`?"),
        None => message.to_string(),
    }
}

/// The candidate nearest to `name`, if it is close: at most a third of its letters (at least
/// one) inserted, removed or replaced.
pub(super) fn nearest<'a>(
    name: &str,
    candidates: impl Iterator<Item = &'a str>,
) -> Option<&'a str> {
    candidates
        .map(|c| (edit_distance(name, c), c))
        .min_by_key(|(d, _)| *d)
        .filter(|(d, c)| *d <= (c.chars().count() / 3).max(1))
        .map(|(_, c)| c)
}

/// The Levenshtein distance between `a` and `b` (insertions, deletions and substitutions of
/// characters).
fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut row: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut prev = row[0];
        row[0] = i + 1;
        for (j, cb) in b.iter().enumerate() {
            let next = (row[j + 1] + 1)
                .min(row[j] + 1)
                .min(prev + usize::from(ca != *cb));
            prev = row[j + 1];
            row[j + 1] = next;
        }
    }
    row[b.len()]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_misspelt_key_gets_the_nearest_field_and_a_foreign_one_none() {
        let m = "unknown field `frequncy_hz`, expected one of `kind`, `frequency_hz`, `periods`";
        assert!(with_suggestion(m).ends_with("; did you mean `frequency_hz`?"));
        let far = "unknown field `colour`, expected one of `kind`, `frequency_hz`, `periods`";
        assert_eq!(with_suggestion(far), far);
        let two = "unknown field `kindd`, expected `kind` or `file`";
        assert!(with_suggestion(two).ends_with("did you mean `kind`?"));
        assert_eq!(
            with_suggestion("invalid type: string"),
            "invalid type: string"
        );
        assert_eq!(edit_distance("kitten", "sitting"), 3);
        assert_eq!(edit_distance("", "abc"), 3);
    }
}
