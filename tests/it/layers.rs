//! The library's layers import only downwards. Each top-level module of `src/` has a layer;
//! a `use crate::x` or `crate::x::` in a module's code (not its comments, not its tests) must
//! name a module of a lower layer, or its own. The order is docs/ARCHITECTURE.md's.
use std::path::Path;

/// Layers, lowest first; modules in one layer do not import each other.
const LAYERS: &[&[&str]] = &[
    &["reference", "math", "files"],
    &["model", "measure", "audio"],
    &["statics", "contact", "excitation"],
    &["system"],
    &["linear", "transient"],
    &["scenario", "record"],
    &["analysis"],
    &["population"],
    &["calibrate", "design"],
    &["report"],
];

fn layer_of(module: &str) -> Option<usize> {
    LAYERS.iter().position(|l| l.contains(&module))
}

/// The crate modules a source text uses in its code, before its `#[cfg(test)]` part.
fn imports(text: &str) -> Vec<String> {
    let mut out = Vec::new();
    for line in text.lines() {
        let code = line.trim_start();
        if code.starts_with("#[cfg(test)]") {
            break;
        }
        if code.starts_with("//") {
            continue;
        }
        let code = code.split("//").next().unwrap_or("");
        let mut rest = code;
        while let Some(i) = rest.find("crate::") {
            let after = &rest[i + "crate::".len()..];
            let name: String = after
                .chars()
                .take_while(|c| c.is_ascii_alphanumeric() || *c == '_')
                .collect();
            if !name.is_empty() {
                out.push(name);
            }
            rest = after;
        }
    }
    out
}

fn files(dir: &Path, out: &mut Vec<std::path::PathBuf>) {
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            files(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") && p.file_name().unwrap() != "tests.rs" {
            out.push(p);
        }
    }
}

#[test]
fn no_lower_layer_imports_a_higher_one() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut all = Vec::new();
    files(&src, &mut all);
    let mut wrong = Vec::new();
    let mut checked = 0;
    for path in all {
        let rel = path.strip_prefix(&src).unwrap();
        let first = rel
            .components()
            .next()
            .unwrap()
            .as_os_str()
            .to_str()
            .unwrap();
        let module = first.trim_end_matches(".rs");
        // The binary (main.rs, cli/) sits on top and uses the library by its name.
        if matches!(module, "main" | "cli" | "lib") {
            continue;
        }
        let own = layer_of(module)
            .unwrap_or_else(|| panic!("src/{module}: give the module a layer in LAYERS"));
        let text = std::fs::read_to_string(&path).unwrap();
        for used in imports(&text) {
            checked += 1;
            if used == module {
                continue;
            }
            let theirs = layer_of(&used).unwrap_or_else(|| panic!("unknown module crate::{used}"));
            if theirs >= own {
                wrong.push(format!(
                    "{}: uses crate::{used} (layer {theirs}) from layer {own}",
                    rel.display()
                ));
            }
        }
    }
    assert!(
        checked > 100,
        "only {checked} imports found: is the scan broken?"
    );
    assert!(
        wrong.is_empty(),
        "imports against the layer order:\n{}",
        wrong.join("\n")
    );
}

#[test]
fn the_scan_sees_code_and_skips_comments_and_tests() {
    let text = "use crate::model::Ear;\n/// see [`crate::report`]\nlet x = crate::math::root::f(); // crate::analysis\n#[cfg(test)]\nuse crate::scenario;\n";
    assert_eq!(imports(text), ["model", "math"]);
}
