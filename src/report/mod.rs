//! What the jobs print and draw for people: text tables, CSV files, SVG/PNG plots and the
//! paper's figures. Reports format results; they compute no physics (the figures run the
//! analyses they show).
pub mod csv;
pub mod design;
pub mod figures;
pub mod plot;
pub mod population;
pub mod table;
pub mod terminal;
pub mod verify;
