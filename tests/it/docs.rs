//! The documents generated from the code stay in step with it.
use std::path::Path;

#[test]
fn docs_keys_md_is_the_key_registry() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/KEYS.md");
    let text = std::fs::read_to_string(&path).expect("docs/KEYS.md exists");
    assert!(
        text == rwsim::scenario::keys::keys_markdown(),
        "docs/KEYS.md differs from the key registry: regenerate it with \
         `cargo run --release -- keys --markdown > docs/KEYS.md`"
    );
}
