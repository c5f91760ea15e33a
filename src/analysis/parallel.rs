//! Running independent jobs on the cores: rayon's work-stealing pool, one per job (the CLI
//! runs one job per process, on rayon's global pool, sized to [`threads`] when the first
//! parallel map needs it; each call of the Python bindings builds its own, [`in_pool`], of the
//! size the call asks for). A map of one item runs on the caller's thread and starts no pool
//! (each thread costs a glibc malloc arena of address space: the readers of large recordings
//! run within 224 MiB). Results come back in job order, so the output does not depend
//! on the scheduling, and a parallel map inside another shares the same threads instead of
//! starting more.

use rayon::prelude::*;

/// The threads a job uses by default: `RWSIM_THREADS` where it is a count >= 1, else one per
/// available core.
pub fn threads() -> usize {
    std::env::var("RWSIM_THREADS")
        .ok()
        .and_then(|v| v.trim().parse::<usize>().ok())
        .filter(|n| *n >= 1)
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()))
}

/// A pool of `n` threads named `rwsim-<i>`.
fn builder(n: usize) -> rayon::ThreadPoolBuilder {
    rayon::ThreadPoolBuilder::new()
        .num_threads(n)
        .thread_name(|i| format!("rwsim-{i}"))
}

/// Sizes rayon's global pool to [`threads`], once, before its first use.
fn size_the_global_pool() {
    static SIZED: std::sync::Once = std::sync::Once::new();
    SIZED.call_once(|| {
        // An error means the pool exists already: it keeps its size.
        let _ = builder(threads()).build_global();
    });
}

/// `job` on a pool of `threads` threads (the default, [`threads`], where None): every
/// [`parallel_map`] within it runs there.
///
/// # Errors
/// The pool's threads could not be started.
pub fn in_pool<R: Send>(
    threads: Option<usize>,
    job: impl FnOnce() -> R + Send,
) -> Result<R, rayon::ThreadPoolBuildError> {
    let pool = builder(threads.unwrap_or_else(self::threads).max(1)).build()?;
    Ok(pool.install(job))
}

/// `f` applied to every item, in parallel on the current pool (the job's, or the global one);
/// results in item order.
pub fn parallel_map<T: Sync, R: Send>(items: &[T], f: impl Fn(&T) -> R + Sync) -> Vec<R> {
    if items.len() <= 1 {
        return items.iter().map(f).collect();
    }
    if rayon::current_thread_index().is_none() {
        size_the_global_pool();
    }
    // A reference to a Sync closure is Send: the closure need not be.
    let f = &f;
    items.par_iter().map(f).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn results_keep_the_order_of_the_items() {
        let items: Vec<u64> = (0..100).collect();
        let out = parallel_map(&items, |&i| {
            std::thread::sleep(std::time::Duration::from_micros((100 - i) * 10));
            i * i
        });
        assert_eq!(out, items.iter().map(|i| i * i).collect::<Vec<_>>());
    }

    #[test]
    fn a_pool_of_one_runs_every_item_on_one_thread_and_nested_maps_share_it() {
        let items: Vec<u64> = (0..20).collect();
        let names = in_pool(Some(1), || {
            parallel_map(&items, |_| {
                let inner = parallel_map(&[0u8; 3], |_| std::thread::current().id());
                (std::thread::current().id(), inner)
            })
        })
        .unwrap();
        let first = names[0].0;
        assert!(names
            .iter()
            .all(|(id, inner)| *id == first && inner.iter().all(|i| *i == first)));
    }
}
