//! Damaged recordings: `inspect` (and so `verify`, `diff`) reads what can be read and says
//! what is damaged; it never panics or aborts, whatever a bit flip, a zeroed range or a cut
//! does to the length fields (the mcap crate's own message stream allocates whatever a damaged
//! length claims; `record::read` bounds every length).

use crate::common;
use common::Rng;
use rwsim::record::inspect::inspect;

#[test]
fn three_hundred_damaged_copies_of_a_reference_are_read_without_a_panic() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/recordings/ref_hammering.mcap");
    let good = std::fs::read(path).unwrap();
    let whole = inspect("ref", &good).unwrap();
    assert!(whole.complete);
    let mut rng = Rng(0x5eed_1234_abcd_0001);
    let (mut damaged, mut complete) = (0, 0);
    for k in 0..300 {
        let mut b = good.clone();
        match k % 3 {
            0 => {
                let i = 8 + rng.below(b.len() - 16);
                b[i] ^= 1 << rng.below(8);
            }
            1 => {
                let i = 8 + rng.below(b.len() - 16);
                let n = (1 + rng.below(64)).min(b.len() - i);
                b[i..i + n].fill(0);
            }
            _ => b.truncate(8 + rng.below(b.len() - 8)),
        }
        match inspect("damaged", &b) {
            Ok(i) if i.complete => {
                complete += 1;
                // Whatever still reads as complete holds at most the messages of the original.
                assert!(i.message_count <= whole.message_count);
            }
            Ok(i) => {
                damaged += 1;
                assert!(i.truncation.is_some(), "an incomplete file says why");
                assert!(i.recovered_bytes <= b.len() as u64);
            }
            Err(e) => assert!(e.message.contains("not an MCAP") || !e.message.is_empty()),
        }
    }
    // The mutations really damage files (cuts alone are a third of them).
    assert!(damaged >= 100, "{damaged} damaged, {complete} complete");
}
