//! What a design needs of its scenario, checked before any ear is evaluated (bad input, exit 2,
//! otherwise).

use super::{ears, StudyError};
use crate::scenario::ScenarioSet;

/// The keys a design sets itself, which a population must not vary.
const DESIGN_KEYS: [&str; 3] = [
    "preload_n",
    "suspension.stiffness_n_per_m",
    "suspension.cable_length_m",
];

/// The design of `set` refused with `message` (bad input).
pub(super) fn invalid(set: &ScenarioSet, message: String) -> StudyError {
    StudyError::Invalid {
        file: set.file.clone(),
        message,
    }
}

/// What a design needs of its scenario: one implanted case without a niche wall, and a
/// population that leaves the design's own keys alone.
pub(super) fn check(set: &ScenarioSet) -> Result<(), StudyError> {
    crate::population::plan::one_implanted_ear(
        set,
        "a design",
        "searches one ear's preload",
        "; the suspensions are design.suspension_stiffness_n_per_m",
    )
    .map_err(|m| invalid(set, m.to_string()))?;
    let case = &set.cases[0];
    if case.validated.model.niche_wall.is_some() {
        return Err(invalid(set, "niche_wall.clearance_m: a design's long-term preload leaves out the niche wall (remove [niche_wall])".into()));
    }
    // The design's suspension in the scenario: a key that conflicts with it (a cable length)
    // is the user's input, refused once here rather than as every ear's failure.
    if let Some(&c_su) = case.scenario.design.suspension_stiffness_n_per_m.first() {
        ears::validated(set, c_su).map_err(|m| StudyError::Invalid {
            file: set.file.clone(),
            message: format!(
                "with the design's suspension (design.suspension_stiffness_n_per_m): {m}"
            ),
        })?;
    }
    let vary = &case.scenario.population.vary;
    if let Some((i, v)) = vary
        .iter()
        .enumerate()
        .find(|(_, v)| DESIGN_KEYS.contains(&v.key.as_str()))
    {
        return Err(invalid(
            set,
            format!(
                "population.vary[{i}].key = \"{}\": a design sets the preload and the suspension itself (vary other keys: design.preload_n and design.suspension_stiffness_n_per_m are searched)",
                v.key
            ),
        ));
    }
    Ok(())
}
