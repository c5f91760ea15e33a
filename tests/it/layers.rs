//! The library's layers import only downwards. Each top-level module of `src/` has a layer;
//! a `use crate::x` or `crate::x::` in a module's code (not its comments, not its tests) must
//! name a module of a lower layer, or its own. The order is docs/ARCHITECTURE.md's.
use std::path::Path;

/// Layers, lowest first; modules in one layer do not import each other.
const LAYERS: &[&[&str]] = &[
    &["reference", "math", "files", "interrupt", "failure"],
    &["model", "measure", "audio"],
    &["statics", "contact", "excitation"],
    &["system"],
    &["linear", "transient"],
    &["scenario", "record"],
    &["analysis", "study"],
    &["population"],
    &["calibrate", "design"],
    &["report"],
];

fn layer_of(module: &str) -> Option<usize> {
    LAYERS.iter().position(|l| l.contains(&module))
}

/// The code of a source text before its `#[cfg(test)]` part, line by line, comments left out.
fn code_lines(text: &str) -> impl Iterator<Item = &str> {
    text.lines()
        .map(str::trim_start)
        .take_while(|l| !l.starts_with("#[cfg(test)]"))
        .filter(|l| !l.starts_with("//"))
        .map(|l| l.split("//").next().unwrap_or(""))
}

/// The crate modules a source text uses in its code, before its `#[cfg(test)]` part.
fn imports(text: &str) -> Vec<String> {
    let mut out = Vec::new();
    for code in code_lines(text) {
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

/// The module path of a source file under `src/`: `analysis/liftoff.rs` is
/// `analysis::liftoff`, `record/walk/mod.rs` is `record::walk`.
fn module_path(rel: &Path) -> Vec<String> {
    let mut parts: Vec<String> = rel
        .iter()
        .map(|c| c.to_str().unwrap().trim_end_matches(".rs").to_string())
        .collect();
    if parts.last().is_some_and(|p| p == "mod") {
        parts.pop();
    }
    parts
}

/// The sibling modules (same parent, `among`) that a file's code names, by `super::x` or
/// `crate::<parent>::x`, before its `#[cfg(test)]` part.
fn sibling_uses(text: &str, parent: &[String], among: &[String]) -> Vec<String> {
    let prefix = format!("crate::{}::", parent.join("::"));
    let mut out = Vec::new();
    for code in code_lines(text) {
        for pat in ["super::", prefix.as_str()] {
            let mut rest = code;
            while let Some(i) = rest.find(pat) {
                // `super::super::` and `crate::a::b` from elsewhere are not a sibling's name.
                let before = &rest[..i];
                let after = &rest[i + pat.len()..];
                rest = after;
                if pat == "super::" && before.ends_with("super::") {
                    continue;
                }
                let name: String = after
                    .chars()
                    .take_while(|c| c.is_ascii_alphanumeric() || *c == '_')
                    .collect();
                if among.contains(&name) && !out.contains(&name) {
                    out.push(name);
                }
            }
        }
    }
    out
}

/// A circle in `edges` (module -> the siblings it uses), if there is one.
fn circle(edges: &std::collections::BTreeMap<String, Vec<String>>) -> Option<Vec<String>> {
    fn visit(
        n: &str,
        edges: &std::collections::BTreeMap<String, Vec<String>>,
        path: &mut Vec<String>,
        done: &mut std::collections::BTreeSet<String>,
    ) -> Option<Vec<String>> {
        if let Some(i) = path.iter().position(|p| p == n) {
            let mut c = path[i..].to_vec();
            c.push(n.to_string());
            return Some(c);
        }
        if done.contains(n) {
            return None;
        }
        path.push(n.to_string());
        for m in edges.get(n).into_iter().flatten() {
            if let Some(c) = visit(m, edges, path, done) {
                return Some(c);
            }
        }
        path.pop();
        done.insert(n.to_string());
        None
    }
    let mut done = std::collections::BTreeSet::new();
    edges
        .keys()
        .find_map(|n| visit(n, edges, &mut Vec::new(), &mut done))
}

/// Inside a folder, the files import one another without a circle: a type two of them share
/// lives in a third (or in the folder's `mod.rs`), not in one of its callers. `super::x` and
/// `crate::folder::x` both count; a module's use of its folder's `mod.rs` does not.
#[test]
fn no_two_files_of_a_folder_import_each_other_in_a_circle() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut all = Vec::new();
    files(&src, &mut all);
    let mut by_parent: std::collections::BTreeMap<Vec<String>, Vec<(String, String)>> =
        Default::default();
    for path in &all {
        let m = module_path(path.strip_prefix(&src).unwrap());
        if m.len() < 2 {
            continue;
        }
        let (name, parent) = m.split_last().unwrap();
        by_parent
            .entry(parent.to_vec())
            .or_default()
            .push((name.clone(), std::fs::read_to_string(path).unwrap()));
    }
    let mut circles = Vec::new();
    let mut edges_seen = 0;
    for (parent, modules) in &by_parent {
        let names: Vec<String> = modules.iter().map(|(n, _)| n.clone()).collect();
        let edges: std::collections::BTreeMap<String, Vec<String>> = modules
            .iter()
            .map(|(n, text)| {
                let mut uses = sibling_uses(text, parent, &names);
                uses.retain(|u| u != n);
                edges_seen += uses.len();
                (n.clone(), uses)
            })
            .collect();
        if let Some(c) = circle(&edges) {
            circles.push(format!("src/{}: {}", parent.join("/"), c.join(" -> ")));
        }
    }
    assert!(
        edges_seen > 50,
        "only {edges_seen} sibling imports found: is the scan broken?"
    );
    assert!(
        circles.is_empty(),
        "import circles:\n{}",
        circles.join("\n")
    );
}

#[test]
fn the_sibling_scan_reads_super_and_crate_paths_and_finds_a_circle() {
    let parent = ["analysis".to_string()];
    let among = ["onset".to_string(), "liftoff".to_string()];
    let text = "use super::onset::f;\nuse crate::analysis::liftoff::T;\nuse super::super::x;\n// super::liftoff\n";
    assert_eq!(sibling_uses(text, &parent, &among), ["onset", "liftoff"]);
    let edges = [
        ("a".to_string(), vec!["b".to_string()]),
        ("b".to_string(), vec!["c".to_string()]),
        ("c".to_string(), vec!["a".to_string()]),
    ]
    .into_iter()
    .collect();
    assert_eq!(circle(&edges).unwrap(), ["a", "b", "c", "a"]);
    let line = [("a".to_string(), vec!["b".to_string()])]
        .into_iter()
        .collect();
    assert_eq!(circle(&line), None);
}
