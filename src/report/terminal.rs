//! Text for a terminal from untrusted sources: what a recording, a shard line or a scenario
//! carries is printed with its control characters escaped, so that an escape sequence in a
//! file (`git_revision = "9\x1b[31m..."`) reaches the terminal as the visible text `\u{1b}`
//! instead of recolouring or rewriting the screen.

/// `text` with every control character but newline and tab written as `\u{XX}`: C0 (U+0000 to
/// U+001F, carriage return included), DEL (U+007F) and C1 (U+0080 to U+009F).
pub fn escape_controls(text: &str) -> std::borrow::Cow<'_, str> {
    let bad = |c: char| c.is_control() && c != '\n' && c != '\t';
    if !text.chars().any(bad) {
        return std::borrow::Cow::Borrowed(text);
    }
    let mut s = String::with_capacity(text.len() + 8);
    for c in text.chars() {
        if bad(c) {
            s.push_str(&format!("\\u{{{:x}}}", c as u32));
        } else {
            s.push(c);
        }
    }
    std::borrow::Cow::Owned(s)
}

/// `x` in `unit` for a person: 4 significant digits with an SI prefix for SI units
/// (`3.300 mN`, `44.61 ns`, `1.500 kHz`, `0.1000 mm`...), fixed decimals for `%`, `dB` and
/// `dB SPL`, and plain digits for counts and unitless values; never a negative zero, never
/// NaN (written as "not finite").
pub fn si(x: f64, unit: &str) -> String {
    if !x.is_finite() {
        return "not finite".into();
    }
    let x = if x == 0.0 { 0.0 } else { x }; // -0.0 -> 0.0
    match unit {
        "%" => return format!("{} %", fixed(x, 3)),
        "dB" | "dB SPL" => return format!("{} {unit}", fixed(x, 2)),
        "" | "-" => {
            return if x.fract() == 0.0 && x.abs() < 1e15 {
                format!("{x:.0}")
            } else {
                significant(x)
            }
        }
        _ => {}
    }
    // Prefixes only for the base units a prefix reads well on.
    let prefixable = matches!(
        unit,
        "N" | "s" | "m" | "Hz" | "m/s" | "N/m" | "g" | "V" | "Pa"
    );
    if !prefixable || x == 0.0 {
        return format!("{} {unit}", significant(x));
    }
    const PREFIXES: [(i32, &str); 9] = [
        (-15, "f"),
        (-12, "p"),
        (-9, "n"),
        (-6, "u"),
        (-3, "m"),
        (0, ""),
        (3, "k"),
        (6, "M"),
        (9, "G"),
    ];
    let e = x.abs().log10().floor() as i32;
    let (p, name) = PREFIXES
        .iter()
        .rev()
        .find(|(p, _)| e >= *p)
        .copied()
        .unwrap_or(PREFIXES[0]);
    let scaled = x / 10f64.powi(p);
    let digits = (3 - (scaled.abs().log10().floor() as i32)).clamp(0, 3) as usize;
    format!("{} {name}{unit}", fixed(scaled, digits))
}

/// `x` with `digits` decimals, without a negative zero.
pub fn fixed(x: f64, digits: usize) -> String {
    let s = format!("{x:.digits$}");
    if s.starts_with('-') && s[1..].chars().all(|c| c == '0' || c == '.') {
        s[1..].to_string()
    } else {
        s
    }
}

/// 4 significant digits, in scientific notation outside 1e-3..1e6.
fn significant(x: f64) -> String {
    let a = x.abs();
    if a != 0.0 && !(1e-3..1e6).contains(&a) {
        let s = format!("{x:.3e}");
        return s;
    }
    let digits = if a == 0.0 {
        0
    } else {
        (3 - a.log10().floor() as i32).clamp(0, 6) as usize
    };
    fixed(x, digits)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn escapes_are_made_visible_and_plain_text_is_kept() {
        assert_eq!(escape_controls("a\tb\nc"), "a\tb\nc");
        assert_eq!(escape_controls("9\x1b[31mred"), "9\\u{1b}[31mred");
        assert_eq!(
            escape_controls("x\ry\u{7f}\u{9b}"),
            "x\\u{d}y\\u{7f}\\u{9b}"
        );
        assert_eq!(escape_controls("ünïcode µm"), "ünïcode µm");
    }

    #[test]
    fn numbers_for_people_have_prefixes_units_and_no_negative_zero() {
        assert_eq!(si(3.3e-3, "N"), "3.300 mN");
        assert_eq!(si(-4.461e-8, "s"), "-44.61 ns");
        assert_eq!(si(1500.0, "Hz"), "1.500 kHz");
        assert_eq!(si(525.474, "Hz"), "525.5 Hz");
        assert_eq!(si(10.0, "s"), "10.00 s");
        assert_eq!(si(-0.0, "N"), "0 N");
        assert_eq!(si(-0.0001, "%"), "0.000 %");
        assert_eq!(si(110.004, "dB SPL"), "110.00 dB SPL");
        assert_eq!(si(71791.0, ""), "71791");
        assert_eq!(si(0.25, "-"), "0.2500");
        assert_eq!(si(f64::NAN, "N"), "not finite");
        assert_eq!(si(2.0e-7, "m^2"), "2.000e-7 m^2");
        assert_eq!(fixed(-0.0004, 3), "0.000");
    }
}
