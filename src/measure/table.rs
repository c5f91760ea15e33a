//! Numeric CSV tables of measurements: a header of column names, then rows of numbers. Errors
//! name the file, the line and the column.

/// A read table: column names and columns of numbers.
#[derive(Debug, Clone, PartialEq)]
pub struct Table {
    /// File name, for messages.
    pub file: String,
    /// Column names in file order.
    pub names: Vec<String>,
    /// Columns, each as long as the table.
    pub columns: Vec<Vec<f64>>,
}

/// Why a table or its content cannot be used.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{file}: {message}")]
pub struct MeasureError {
    /// File.
    pub file: String,
    /// What is wrong, where, and what is allowed.
    pub message: String,
}

/// The lines of a CSV text that carry content, with their 1-based line numbers: blank lines
/// and `#` comments are skipped.
pub fn content_lines(text: &str) -> impl Iterator<Item = (usize, &str)> {
    text.lines()
        .enumerate()
        .map(|(i, l)| (i + 1, l))
        .filter(|(_, l)| !l.trim().is_empty() && !l.trim_start().starts_with('#'))
}

/// A cell as quoted in an error: at most 40 characters (a 1 MB field is not echoed).
fn clip(cell: &str) -> String {
    match cell.char_indices().nth(40) {
        Some((i, _)) => format!("{}...", &cell[..i]),
        None => cell.to_string(),
    }
}

impl Table {
    /// Parses CSV text (comma-separated; lines starting with `#` and blank lines skipped).
    pub fn parse(file: &str, text: &str) -> Result<Self, MeasureError> {
        let err = |m: String| MeasureError {
            file: file.to_string(),
            message: m,
        };
        // A byte-order mark (spreadsheets write one) is not part of the first column's name.
        let text = text.strip_prefix('\u{feff}').unwrap_or(text);
        let mut lines = content_lines(text);
        let (_, header) = lines
            .next()
            .ok_or_else(|| err("empty file (no header)".into()))?;
        let names: Vec<String> = header.split(',').map(|s| s.trim().to_string()).collect();
        let mut columns = vec![Vec::new(); names.len()];
        for (n, line) in lines {
            let cells: Vec<&str> = line.split(',').map(str::trim).collect();
            if cells.len() != names.len() {
                return Err(err(format!(
                    "line {}: {} values, the header has {} columns",
                    n,
                    cells.len(),
                    names.len()
                )));
            }
            for (k, c) in cells.iter().enumerate() {
                let v: f64 = c.parse().map_err(|_| {
                    err(format!(
                        "line {}, column `{}`: `{}` is not a number",
                        n,
                        clip(&names[k]),
                        clip(c)
                    ))
                })?;
                if !v.is_finite() {
                    return Err(err(format!(
                        "line {}, column `{}`: {c} (values must be finite numbers)",
                        n, names[k]
                    )));
                }
                columns[k].push(v);
            }
        }
        if columns.first().is_none_or(|c| c.is_empty()) {
            return Err(err("no data rows".into()));
        }
        Ok(Self {
            file: file.to_string(),
            names,
            columns,
        })
    }

    /// Reads and parses a file.
    pub fn read(path: &std::path::Path) -> Result<Self, MeasureError> {
        let file = path.display().to_string();
        let text =
            crate::files::read_input_text(path, crate::files::MAX_TEXT_BYTES).map_err(|e| {
                MeasureError {
                    file: file.clone(),
                    message: e.message,
                }
            })?;
        Self::parse(&file, &text)
    }

    /// The column `name`, or an error listing what the file has.
    pub fn column(&self, name: &str) -> Result<&[f64], MeasureError> {
        self.names
            .iter()
            .position(|n| n == name)
            .map(|i| self.columns[i].as_slice())
            .ok_or_else(|| MeasureError {
                file: self.file.clone(),
                message: format!(
                    "no column `{name}` (the header has: {})",
                    self.names.join(", ")
                ),
            })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn errors_name_line_and_column() {
        let e = Table::parse("d.csv", "t_s,y_m\n0,1\n1,x\n").unwrap_err();
        assert!(e.to_string().contains("line 3, column `y_m`"), "{e}");
        let e = Table::parse("d.csv", "t_s,y_m\n0,NaN\n").unwrap_err();
        assert!(e.to_string().contains("finite"), "{e}");
        let e = Table::parse("d.csv", "t_s,y_m\n0\n").unwrap_err();
        assert!(e.to_string().contains("header has 2"), "{e}");
        let t = Table::parse("d.csv", "# comment\nt_s, y_m\n0, 1\n").unwrap();
        assert_eq!(t.column("y_m").unwrap(), &[1.0]);
        assert!(t
            .column("f_n")
            .unwrap_err()
            .to_string()
            .contains("t_s, y_m"));
    }
}
