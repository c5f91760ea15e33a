//! `freq` on scenarios/preload.toml: 6 equilibria and 6 x 1000 frequency points.
//! Target (issue 2): 20 ms or less.

use criterion::{criterion_group, criterion_main, Criterion};
use std::path::Path;

fn freq_preload(c: &mut Criterion) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/preload.toml");
    c.bench_function(
        "freq preload.toml (load + 6 equilibria + 6x1000 points)",
        |b| {
            b.iter(|| {
                let set = rwsim::scenario::load_file(&path, &[]).unwrap();
                std::hint::black_box(rwsim::analysis::freq::run(&set).unwrap())
            })
        },
    );
}

criterion_group!(benches, freq_preload);
criterion_main!(benches);
