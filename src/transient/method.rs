//! The integration methods the driver offers: three implicit ones of diffsol, the explicit
//! core for non-stiff runs, and two per-segment choices between the explicit one and an
//! implicit one ([`super::stiffness`]); and the method of one segment ([`Segment`]), the
//! choice resolved.

/// Integration method.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Method {
    /// Variable-order BDF (diffsol `bdf`); restarts at order 1 after every mode switch.
    Bdf,
    /// ESDIRK 3(4) (diffsol `esdirk34`): one-step, so a mode switch costs no order.
    Esdirk34,
    /// TR-BDF2 (diffsol `tr_bdf2`), second order.
    TrBdf2,
    /// Tsitouras 5(4) on the stack ([`super::rk`]): explicit, with dense output; for
    /// non-stiff runs (the ear is stable with it up to steps of about 190 us,
    /// |lambda|max = 1.6e4 1/s).
    Tsit45,
    /// Per segment: tsit45 where the segment is not stiff ([`super::stiffness`]), BDF where it
    /// is (oscillating inputs).
    AutoBdf,
    /// Per segment: tsit45 where the segment is not stiff, ESDIRK 3(4) where it is (holds,
    /// steps, sampled inputs).
    AutoEsdirk34,
}

impl Method {
    /// Which code integrates with this method, as a recording's metadata says it (`solver`):
    /// rwsim's own explicit core ([`super::rk`]) or a diffsol solver, and for an `auto` method
    /// which serves where (the run's summary counts its explicit segments).
    pub fn solver_text(self) -> &'static str {
        match self {
            Self::Bdf => "diffsol bdf",
            Self::Esdirk34 => "diffsol esdirk34",
            Self::TrBdf2 => "diffsol tr_bdf2",
            Self::Tsit45 => "rwsim tsit45 (Tsitouras 5(4), its own explicit core)",
            Self::AutoBdf => {
                "auto_bdf: rwsim tsit45 (Tsitouras 5(4)) on the segments that are not stiff, diffsol bdf on the others"
            }
            Self::AutoEsdirk34 => {
                "auto_esdirk34: rwsim tsit45 (Tsitouras 5(4)) on the segments that are not stiff, diffsol esdirk34 on the others"
            }
        }
    }

    /// The name used in scenarios and results.
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Bdf => "bdf",
            Self::Esdirk34 => "esdirk34",
            Self::TrBdf2 => "tr_bdf2",
            Self::Tsit45 => "tsit45",
            Self::AutoBdf => "auto_bdf",
            Self::AutoEsdirk34 => "auto_esdirk34",
        }
    }

    /// How the method of each segment is chosen: fixed, or per segment with an implicit
    /// fallback where a segment is stiff.
    pub fn choice(self) -> Choice {
        match self {
            Self::Bdf => Choice::Fixed(Segment::Implicit(Implicit::Bdf)),
            Self::Esdirk34 => Choice::Fixed(Segment::Implicit(Implicit::Esdirk34)),
            Self::TrBdf2 => Choice::Fixed(Segment::Implicit(Implicit::TrBdf2)),
            Self::Tsit45 => Choice::Fixed(Segment::Explicit),
            Self::AutoBdf => Choice::PerSegment(Implicit::Bdf),
            Self::AutoEsdirk34 => Choice::PerSegment(Implicit::Esdirk34),
        }
    }
}

/// How a [`Method`] chooses the method of each segment.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Choice {
    /// The same for every segment.
    Fixed(Segment),
    /// The explicit core where a segment is not stiff, else this implicit method.
    PerSegment(Implicit),
}

/// The method of one integration segment: the per-segment choice resolved.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Segment {
    /// The explicit core on the stack ([`super::rk`]).
    Explicit,
    /// One of diffsol's implicit methods.
    Implicit(Implicit),
}

/// diffsol's implicit methods.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Implicit {
    /// Variable-order BDF (`bdf`).
    Bdf,
    /// ESDIRK 3(4) (`esdirk34`).
    Esdirk34,
    /// TR-BDF2 (`tr_bdf2`).
    TrBdf2,
}
