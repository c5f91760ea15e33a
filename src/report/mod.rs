//! Outputs of the frequency-domain job: text table, CSV, SVG.
pub mod csv;
pub mod figures;
pub mod plot;
pub mod progress;
pub mod table;
