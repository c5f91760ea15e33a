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
    /// Verner's 6(5) pair on the stack ([`super::rk::vern6`]): explicit, 8 evaluations a step
    /// and 1 more for its dense output of order 5; for non-stiff runs at tight tolerances.
    Vern65,
    /// Per segment: the explicit core where the segment is not stiff ([`super::stiffness`];
    /// its pair by [`Explicit::for_run`]), BDF where it is (oscillating inputs).
    AutoBdf,
    /// Per segment: the explicit core where the segment is not stiff, ESDIRK 3(4) where it is
    /// (holds, steps, sampled inputs).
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
            Self::Vern65 => "rwsim vern65 (Verner 6(5), its own explicit core)",
            Self::AutoBdf => {
                "auto_bdf: rwsim's explicit core on the segments that are not stiff (vern65, Verner 6(5), for a smooth input at rtol <= 1e-7, else tsit45, Tsitouras 5(4)), diffsol bdf on the others"
            }
            Self::AutoEsdirk34 => {
                "auto_esdirk34: rwsim's explicit core on the segments that are not stiff (vern65, Verner 6(5), for a smooth input at rtol <= 1e-7, else tsit45, Tsitouras 5(4)), diffsol esdirk34 on the others"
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
            Self::Vern65 => "vern65",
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
            Self::Tsit45 => Choice::Fixed(Segment::Explicit(Explicit::Tsit5)),
            Self::Vern65 => Choice::Fixed(Segment::Explicit(Explicit::Vern6)),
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
    /// The explicit core where a segment is not stiff (its pair by [`Explicit::for_run`]),
    /// else this implicit method.
    PerSegment(Implicit),
}

/// The method of one integration segment: the per-segment choice resolved.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Segment {
    /// The explicit core on the stack ([`super::rk`]) with this pair.
    Explicit(Explicit),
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

/// The explicit core's pairs ([`super::rk`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Explicit {
    /// Tsitouras 5(4).
    Tsit5,
    /// Verner 6(5).
    Vern6,
}

/// The largest relative tolerance at which the per-segment choice takes Verner's pair.
pub const VERN6_MAX_RTOL: f64 = 1e-7;

impl Explicit {
    /// The pair of an `auto` method's explicit segments, by measurement (docs/PERFORMANCE.md):
    /// Verner 6(5) where the input is smooth between its breakpoints and rtol <=
    /// [`VERN6_MAX_RTOL`], Tsitouras 5(4) otherwise.
    ///
    /// A Verner step costs 8 evaluations and 1 more when it is interpolated (a recording
    /// interpolates nearly every step), a Tsitouras step 6. On the default run Verner's pair
    /// takes 2705 / 4139 / 4893 steps at rtol 1e-6 / 1e-8 / 1e-10 against 4377 / 8957 / 12834:
    /// the process's CPU 6 % less at 1e-6, 16 % at 1e-8, 18 % at 1e-10; the liftoff job's
    /// trials (rtol 1e-6) take the same CPU with either, so they keep Tsitouras' pair (and
    /// their onsets). A sampled input (a cubic spline, its third derivative jumping at every
    /// sample) keeps the step at order 3 wherever it straddles a knot: the audio run takes
    /// 127 767 Verner steps against 164 026, and 14 % more CPU.
    pub fn for_run(rtol: f64, input_smooth: bool) -> Self {
        if input_smooth && rtol <= VERN6_MAX_RTOL {
            Self::Vern6
        } else {
            Self::Tsit5
        }
    }
}
