//! The table of every scenario key. Order: top-level keys, then the sections in the order of
//! [`crate::scenario::types::Scenario`]; `rwsim keys`, `rwsim defaults` and `docs/KEYS.md`
//! follow it.
use super::{Bound, Key, Kind, Range};
use crate::model::Configuration;
use crate::scenario::types::{AudioDrive, ContactKind, ExcitationKind, LigamentKind, Scenario};

const REAL: Kind = Kind::Real;
const LIST: Kind = Kind::RealList;
const NO_RANGE: Range = Range::FINITE;

fn implanted(s: &Scenario) -> bool {
    s.configuration == Configuration::Implanted
}
fn layer(s: &Scenario) -> bool {
    s.contact == ContactKind::Layer
}
fn generated_grid(s: &Scenario) -> bool {
    s.frequencies.list_hz.is_none()
}
fn grid_with_stop(s: &Scenario) -> bool {
    s.frequencies.list_hz.is_none() && s.frequencies.points > 1
}
fn even_steps(s: &Scenario) -> bool {
    s.rwm.step_y_m.is_none()
}
fn not_tabulated(s: &Scenario) -> bool {
    s.annular_ligament.law != LigamentKind::Tabulated
}
fn scaled_law(s: &Scenario) -> bool {
    matches!(
        s.annular_ligament.law,
        LigamentKind::Quadratic | LigamentKind::Power | LigamentKind::Exponential
    )
}
fn power_law(s: &Scenario) -> bool {
    s.annular_ligament.law == LigamentKind::Power
}
fn tabulated(s: &Scenario) -> bool {
    s.annular_ligament.law == LigamentKind::Tabulated
}
fn chirp(s: &Scenario) -> bool {
    s.excitation.kind == ExcitationKind::Chirp
}
fn step(s: &Scenario) -> bool {
    s.excitation.kind == ExcitationKind::Step
}
fn audio(s: &Scenario) -> bool {
    s.excitation.kind == ExcitationKind::Audio
}
fn audio_equivalent(s: &Scenario) -> bool {
    audio(s) && s.excitation.drive == AudioDrive::Equivalent
}
fn wall(s: &Scenario) -> bool {
    s.niche_wall.clearance_m.is_some()
}

/// Masses of the ear and the actuator: milligrams, so from 1 ng to 1 g (a positive floor, so
/// that 1/m and F/c stay finite).
const MASS: Range = Range::closed(1e-12, 1e-3);
/// Stiffnesses: the softest suspension is 0.01 N/m, the stiffest element 50 kN/m; 1e10 N/m
/// holds a displacement as rigidly as the integrator can resolve.
const STIFFNESS: Range = Range::closed(1e-6, 1e10);
/// Dampings: at most 134 N s/m (Table 1's d2).
const DAMPING: Range = Range::closed(0.0, 1e4);
/// Frequencies of the analyses: the model's masses and stiffnesses mean nothing far outside
/// the audible range.
const FREQ: Range = Range::closed(1e-2, 1e6);
/// Excitation frequencies: 1 Hz to 100 kHz.
const EXC_FREQ: Range = Range::closed(1.0, 1e5);
/// Times of a run or hold: up to a day.
const TIME: Range = Range::closed(1e-9, 1e5);
/// Start times: from 0 to a day.
const START: Range = Range::closed(0.0, 1e5);
/// Sound levels: below -50 dB SPL nothing moves; 194 dB SPL is the largest undistorted sound.
const LEVEL: Range = Range::closed(-50.0, 200.0);
/// Relative tolerances of the integrator.
const RTOL: Range = Range::closed(1e-12, 1e-2);
/// Absolute displacement tolerances: displacements are nanometres to micrometres.
const ATOL: Range = Range::closed(1e-20, 1e-9);
/// Lengths inside the ear: up to a centimetre.
const LENGTH: Range = Range::closed(1e-12, 1e-2);
/// Period counts.
const PERIODS: Range = Range::closed(1e-3, 1e6);

/// Every scenario key.
pub static KEYS: &[Key] = &[
    // Top level.
    Key::new("description", Kind::Text, "", NO_RANGE, "free text shown in reports"),
    Key::new(
        "configuration",
        Kind::Choice(&["forward", "actuator", "implanted"]),
        "",
        NO_RANGE,
        "which model: forward stimulation (Fig. 5a), the actuator alone (Fig. 9a) or implanted (Fig. 10)",
    )
    .paper("Section 4"),
    Key::new(
        "contact",
        Kind::Choice(&["rigid", "layer"]),
        "",
        NO_RANGE,
        "contact between housing and RWM: rigid, or through the intermediate layer [layer]",
    )
    .paper("Section 6.4"),
    Key::new("preload_n", REAL, "N", Range::closed(1e-9, 1.0), "static preload F_p of the housing on the RWM")
        .paper("Eq. 2")
        .why("the implanted configuration needs a preload")
        .when(implanted, "configuration = \"implanted\""),
    // [frequencies]
    Key::new("frequencies.start_hz", REAL, "Hz", FREQ, "first frequency of the grid")
        .when(generated_grid, "list_hz is absent"),
    Key::new("frequencies.stop_hz", REAL, "Hz", FREQ, "last frequency of the grid (> start_hz)")
        .when(grid_with_stop, "list_hz is absent and points > 1"),
    Key::new(
        "frequencies.points",
        Kind::Count,
        "-",
        Range::closed(1.0, 1e6),
        "number of grid points (1: start_hz alone)",
    )
    .why("an empty frequency grid has nothing to analyse, and a million points are plenty")
    .when(generated_grid, "list_hz is absent"),
    Key::new(
        "frequencies.spacing",
        Kind::Choice(&["log", "linear"]),
        "",
        NO_RANGE,
        "spacing of the generated grid",
    ),
    Key::new(
        "frequencies.list_hz",
        LIST,
        "Hz",
        FREQ,
        "explicit frequencies, strictly increasing; replace the generated grid",
    )
    .optional("the grid from start_hz, stop_hz and points"),
    // [analysis]
    Key::new(
        "analysis.band_hz",
        Kind::Pair,
        "Hz",
        FREQ,
        "band over which the minimum of L_eq,max is reported (low < high)",
    )
    .paper("Section 6.2: 100 Hz - 4 kHz"),
    Key::new(
        "analysis.liftoff_periods",
        REAL,
        "periods",
        Range::closed(1e-6, 1e4),
        "`rwsim liftoff`: periods simulated after the ramp in each onset trial",
    ),
    Key::new(
        "analysis.liftoff_tolerance",
        REAL,
        "-",
        Range::open(0.0, 0.5),
        "`rwsim liftoff`: relative width at which the onset search stops",
    ),
    Key::new(
        "analysis.liftoff_rtol",
        REAL,
        "-",
        RTOL,
        "`rwsim liftoff`: relative tolerance of the onset trials and their distortion continuations",
    ),
    Key::new(
        "analysis.liftoff_atol_m",
        REAL,
        "m",
        ATOL,
        "`rwsim liftoff`: displacement tolerance of the onset trials and their distortion continuations",
    ),
    Key::new(
        "analysis.l_eq_reference",
        Kind::Choice(&["reference_ear", "same_ear"]),
        "",
        NO_RANGE,
        "yardstick y_s,n of L_eq and L_eq,max: the reference ear of Table 2 (fixed), or each ear's own forward response at 60 dB SPL (ASTM F2504)",
    )
    .paper("Eq. 14: y_s,n of the normal ear"),
    // [ear]
    Key::new("ear.m_mi_kg", REAL, "kg", MASS, "malleus-incus mass m_mi").paper("Table 2"),
    Key::new("ear.m_s_kg", REAL, "kg", MASS, "stapes mass m_s").paper("Table 2"),
    Key::new("ear.m_cf_kg", REAL, "kg", MASS, "cochlear-fluid mass m_cf").paper("Table 2"),
    Key::new("ear.c_tm_n_per_m", REAL, "N/m", STIFFNESS, "tympanic-membrane stiffness c_tm")
        .paper("Table 2"),
    Key::new("ear.d_tm_ns_per_m", REAL, "N s/m", DAMPING, "tympanic-membrane damping d_tm")
        .paper("Table 2"),
    Key::new("ear.c_is_n_per_m", REAL, "N/m", STIFFNESS, "incudo-stapedial joint stiffness c_is")
        .paper("Table 2"),
    Key::new("ear.d_is_ns_per_m", REAL, "N s/m", DAMPING, "incudo-stapedial joint damping d_is")
        .paper("Table 2"),
    Key::new("ear.i_h", REAL, "-", Range { lo: Bound::Open(1.0), hi: Bound::Closed(100.0) }, "hydraulic ratio i_h = A_ow / A_rw")
        .paper("Eq. 12-13")
        .why("the oval window is larger than the round window, Eq. 12"),
    // [rwm]
    Key::new("rwm.c1_n_per_m", LIST, "N/m", STIFFNESS, "Kelvin c1 per load step").paper("Table 1"),
    Key::new("rwm.c2_n_per_m", LIST, "N/m", STIFFNESS, "Kelvin c2 per load step").paper("Table 1"),
    Key::new("rwm.d2_ns_per_m", LIST, "N s/m", Range::closed(1e-6, 1e4), "Kelvin d2 per load step").paper("Table 1"),
    Key::new(
        "rwm.step_displacement_m",
        REAL,
        "m",
        Range::closed(1e-12, 1e-3),
        "displacement increment per load step: step k sits at k times this",
    )
    .when(even_steps, "step_y_m is absent"),
    Key::new(
        "rwm.step_y_m",
        LIST,
        "m",
        LENGTH,
        "explicit displacements of the load steps, strictly increasing",
    )
    .optional("step k at k step_displacement_m"),
    Key::new(
        "rwm.fit_degree",
        Kind::Count,
        "-",
        Range::closed(1.0, 5.0),
        "degree of the least-squares polynomials c1(y), c2(y), d2(y) (below the number of steps)",
    )
    .paper("Fig. 4: 3"),
    Key::new(
        "rwm.load_factor",
        REAL,
        "-",
        Range::closed(1e-6, 1e3),
        "pressure-load factor s on the volume coordinate y_cf",
    )
    .paper("Section 3: 12"),
    Key::new(
        "rwm.damping_ns_per_m",
        REAL,
        "N s/m",
        DAMPING,
        "viscous damping d_rw on top of the Kelvin element",
    )
    .paper("Table 2"),
    Key::new(
        "rwm.forward_stiffness_n_per_m",
        REAL,
        "N/m",
        STIFFNESS,
        "linear RWM stiffness c_rw of the forward model",
    )
    .paper("Table 2"),
    Key::new(
        "rwm.long_term_branches",
        Kind::Tables,
        "",
        NO_RANGE,
        "long-term Maxwell branches (at most 2, fractions summing below 1), e.g. [{fraction = 0.2, tau_s = 600}]",
    ),
    Key::new(
        "rwm.long_term_branches[].fraction",
        REAL,
        "-",
        Range::open(0.0, 1.0),
        "fraction of c1 a long-term branch carries",
    )
    .why("a fraction of c1"),
    Key::new(
        "rwm.long_term_branches[].tau_s",
        REAL,
        "s",
        Range::closed(1e-6, 1e7),
        "time constant of a long-term branch",
    ),
    Key::new(
        "rwm.rest_shift_m",
        REAL,
        "m",
        Range::closed(-1e-3, 1e-3),
        "slow shift of the RWM's rest position, positive into the cochlea (a pressure change); 0: none",
    )
    .paper("Fig. 12b"),
    Key::new("rwm.rest_shift_start_s", REAL, "s", START, "start of the rest shift"),
    Key::new(
        "rwm.rest_shift_duration_s",
        REAL,
        "s",
        TIME,
        "duration of the rest shift's sin^2 ramp",
    ),
    // [annular_ligament]
    Key::new(
        "annular_ligament.law",
        Kind::Choice(&["quadratic", "power", "exponential", "tabulated", "linear"]),
        "",
        NO_RANGE,
        "law of the tangent stiffness: c (1 + (y/y0)^2), c (1 + (|y|/y0)^exponent), c exp(|y|/y0), a table, or c",
    ),
    Key::new(
        "annular_ligament.stiffness_n_per_m",
        REAL,
        "N/m",
        STIFFNESS,
        "small-signal stiffness c_ar",
    )
    .paper("Table 2")
    .when(not_tabulated, "law is not \"tabulated\""),
    Key::new("annular_ligament.y0_m", REAL, "m", LENGTH, "nonlinearity scale y0")
        .when(scaled_law, "law = \"quadratic\", \"power\" or \"exponential\""),
    Key::new("annular_ligament.exponent", REAL, "-", Range::closed(1e-3, 20.0), "exponent of the power law")
        .when(power_law, "law = \"power\""),
    Key::new(
        "annular_ligament.table_y_m",
        LIST,
        "m",
        Range::closed(0.0, 1e-2),
        "displacements of the tabulated law, from 0, strictly increasing",
    )
    .when(tabulated, "law = \"tabulated\""),
    Key::new(
        "annular_ligament.table_k_n_per_m",
        LIST,
        "N/m",
        STIFFNESS,
        "tangent stiffnesses of the tabulated law, one per displacement",
    )
    .when(tabulated, "law = \"tabulated\""),
    Key::new(
        "annular_ligament.damping_ns_per_m",
        REAL,
        "N s/m",
        DAMPING,
        "damping d_ar",
    )
    .paper("Table 2"),
    // [actuator]
    Key::new("actuator.m_h_kg", REAL, "kg", MASS, "housing mass m_h").paper("Table 3"),
    Key::new("actuator.m_sm_kg", REAL, "kg", MASS, "seismic mass m_sm").paper("Table 3"),
    Key::new("actuator.c_i_n_per_m", REAL, "N/m", STIFFNESS, "inner stiffness c_i").paper("Table 3"),
    Key::new("actuator.d_i_ns_per_m", REAL, "N s/m", DAMPING, "inner damping d_i")
        .paper("Table 3"),
    Key::new("actuator.k_uf_n_per_v", REAL, "N/V", Range::closed(1e-9, 1.0), "transducer constant k_UF")
        .paper("Table 3"),
    // [suspension]
    Key::new("suspension.stiffness_n_per_m", REAL, "N/m", STIFFNESS, "suspension stiffness c_su")
        .paper("Table 3")
        .optional("from cable_length_m, else 0.01 N/m for the actuator alone and 10 N/m implanted"),
    Key::new(
        "suspension.cable_length_m",
        REAL,
        "m",
        Range::closed(1e-9, 1.0),
        "cable length l_c: c_su = 0.01 N/m (0.05 m / l_c)^3 (not with stiffness_n_per_m)",
    )
    .paper("Eq. 21")
    .optional("the stiffness as above"),
    Key::new("suspension.damping_ns_per_m", REAL, "N s/m", DAMPING, "suspension damping d_su")
        .paper("Table 3"),
    // [layer]
    Key::new("layer.stiffness_n_per_m", REAL, "N/m", STIFFNESS, "intermediate-layer stiffness c_il")
        .paper("Section 6.4: 100")
        .when(layer, "contact = \"layer\""),
    Key::new(
        "layer.damping_ns_per_m",
        REAL,
        "N s/m",
        DAMPING,
        "intermediate-layer damping d_il",
    )
    .paper("Fig. 13: 0.001-0.1")
    .when(layer, "contact = \"layer\""),
    // [forward]
    Key::new("forward.level_db", REAL, "dB SPL", LEVEL, "sound-pressure level at the ear drum")
        .paper("Section 4.1"),
    Key::new(
        "forward.tm_area_m2",
        REAL,
        "m^2",
        Range::closed(1e-12, 1e-3),
        "effective tympanic-membrane area A_tm",
    )
    .paper("Section 4.1"),
    // [excitation]
    Key::new(
        "excitation.kind",
        Kind::Choice(&["sine", "chirp", "step", "none", "audio"]),
        "",
        NO_RANGE,
        "waveform of the actuator force F_e(t) in `rwsim run`; audio: a span of a WAV file",
    ),
    Key::new(
        "excitation.frequency_hz",
        REAL,
        "Hz",
        EXC_FREQ,
        "frequency f (sine; chirp start; F_e,ad and L_eq of the amplitude refer to it)",
    ),
    Key::new("excitation.chirp_end_hz", REAL, "Hz", EXC_FREQ, "chirp end frequency")
        .when(chirp, "kind = \"chirp\""),
    Key::new(
        "excitation.ramp_periods",
        REAL,
        "periods",
        Range::closed(0.0, 1e6),
        "length of the sin^2 ramp in periods of frequency_hz (sine and chirp)",
    ),
    Key::new(
        "excitation.periods",
        REAL,
        "periods",
        PERIODS,
        "periods simulated after the ramp (sine)",
    ),
    Key::new(
        "excitation.duration_s",
        REAL,
        "s",
        TIME,
        "simulated duration, ramp included (at least the ramp): required for chirp, step and none; a sine takes it or periods, not both",
    )
    .optional("a sine runs (ramp_periods + periods) / frequency_hz"),
    Key::new("excitation.step_time_s", REAL, "s", START, "time of the force step")
        .when(step, "kind = \"step\""),
    Key::new("excitation.amplitude_n", REAL, "N", Range::closed(0.0, 1.0), "amplitude A")
        .optional("1.1 F_e,ad unless another amplitude key is given (give at most one)"),
    Key::new(
        "excitation.amplitude_v",
        REAL,
        "V",
        Range::closed(0.0, 1e3),
        "amplitude as a voltage (force = k_UF times this)",
    )
    .optional("as for amplitude_n"),
    Key::new(
        "excitation.amplitude_l_eq_db",
        REAL,
        "dB SPL",
        LEVEL,
        "amplitude as the equivalent level L_eq at frequency_hz",
    )
    .paper("Eq. 14")
    .optional("as for amplitude_n"),
    Key::new(
        "excitation.amplitude_fraction_of_fe_ad",
        REAL,
        "-",
        Range::closed(0.0, 1e3),
        "amplitude as a fraction of F_e,ad = F_p / |G_F| at frequency_hz",
    )
    .paper("Eq. 24")
    .optional("as for amplitude_n"),
    Key::new(
        "excitation.file",
        Kind::Text,
        "",
        NO_RANGE,
        "the WAV file (PCM 8/16/24/32-bit or 32-bit float, any channels and rate >= 2 analysis.band_hz[1]); a relative path is taken from the scenario's folder",
    )
    .why("an audio excitation needs its sound")
    .optional("none: required for kind = \"audio\"")
    .when(audio, "kind = \"audio\""),
    Key::new(
        "excitation.channel",
        Kind::Count,
        "-",
        Range::closed(1.0, 65535.0),
        "the channel of the file, counted from 1",
    )
    .optional("the mean of all channels")
    .when(audio, "kind = \"audio\""),
    Key::new(
        "excitation.start_s",
        REAL,
        "s",
        START,
        "start of the span in the file (its length is duration_s, absent: to the end of the file)",
    )
    .when(audio, "kind = \"audio\""),
    Key::new(
        "excitation.ramp_s",
        REAL,
        "s",
        Range::closed(0.0, 10.0),
        "length of the sin^2 fade-in and fade-out of the span (at most half the span)",
    )
    .when(audio, "kind = \"audio\""),
    Key::new(
        "excitation.level_db_spl",
        REAL,
        "dB SPL",
        LEVEL,
        "level of the sound at the ear: the RMS of the span, re 20 uPa",
    )
    .when(audio_equivalent, "kind = \"audio\" and drive = \"equivalent\""),
    Key::new(
        "excitation.drive",
        Kind::Choice(&["equivalent", "force", "voltage"]),
        "",
        NO_RANGE,
        "how the sound becomes F_e: equivalent (the stapes moves as the normal ear's would at level_db_spl), force (peak amplitude_n), voltage (peak amplitude_v times k_UF)",
    )
    .when(audio, "kind = \"audio\""),
    // [transient]
    Key::new(
        "transient.method",
        Kind::Choice(&["auto", "bdf", "esdirk34", "tr_bdf2", "tsit45", "vern65"]),
        "",
        NO_RANGE,
        "integration method; auto: per segment the explicit core on the stack where the segment is not stiff (vern65, Verner 6(5), for a smooth input at rtol <= 1e-7, else tsit45, Tsitouras 5(4)), else bdf for sine and chirp, esdirk34 for step, none and audio",
    ),
    Key::new("transient.rtol", REAL, "-", RTOL, "relative tolerance of the integrator"),
    Key::new(
        "transient.atol_m",
        REAL,
        "m",
        ATOL,
        "absolute tolerance of displacements (velocities: times 2 pi 10 kHz; RWM branch: times 1000 N/m)",
    ),
    Key::new(
        "transient.restitution",
        REAL,
        "-",
        Range::closed(0.0, 1.0),
        "Newton restitution coefficient e of the housing on the RWM (rigid contact)",
    ),
    Key::new(
        "transient.zeno_velocity_m_per_s",
        REAL,
        "m/s",
        Range::closed(0.0, 1.0),
        "impacts slower than this are plastic, ending impact accumulation",
    ),
    Key::new(
        "transient.zeno_flight_s",
        REAL,
        "s",
        Range::closed(0.0, 1e-3),
        "impacts sooner than this after the previous one are plastic, ending chatter",
    ),
    Key::new(
        "transient.samples_per_period",
        REAL,
        "1/period",
        Range::closed(1e-6, 1e4),
        "recorded samples per period of the excitation (of its highest frequency for a chirp)",
    ),
    Key::new(
        "transient.sample_rate_hz",
        REAL,
        "Hz",
        Range::closed(1e-6, 1e7),
        "recording rate; overrides samples_per_period (long holds want a low rate)",
    )
    .optional("samples_per_period times the excitation frequency"),
    Key::new(
        "transient.preload_setup",
        Kind::Choice(&["relaxed", "quick"]),
        "",
        NO_RANGE,
        "relaxed equilibrium, or applied quickly and the infeed held (then the preload creeps)",
    ),
    // [niche_wall]
    Key::new(
        "niche_wall.clearance_m",
        REAL,
        "m",
        LENGTH,
        "clearance between the housing at equilibrium and the bony niche wall behind it",
    )
    .optional("no wall"),
    Key::new("niche_wall.stiffness_n_per_m", REAL, "N/m", Range::closed(1e-6, 1e10), "wall contact stiffness")
        .when(wall, "clearance_m is given"),
    Key::new("niche_wall.damping_ns_per_m", REAL, "N s/m", DAMPING, "wall contact damping")
        .when(wall, "clearance_m is given"),
    // [creep]
    Key::new(
        "creep.probes",
        Kind::Count,
        "-",
        Range::closed(0.0, 1e4),
        "`rwsim creep`: probes log-spaced from duration/1000 to the duration (plus t = 0)",
    ),
    Key::new(
        "creep.probe_times_s",
        LIST,
        "s",
        START,
        "explicit probe times, increasing, within the duration",
    )
    .optional("the log-spaced probes"),
    Key::new(
        "creep.frequencies_hz",
        LIST,
        "Hz",
        FREQ,
        "frequencies of F_e,ad and L_eq,max at each probe",
    ),
    Key::new(
        "creep.burst_fraction_of_initial_fe_ad",
        REAL,
        "-",
        Range::closed(1e-6, 1e3),
        "a sine burst at the first frequency, this fraction of the F_e,ad at t = 0, run from each probe's state",
    )
    .optional("no burst"),
    Key::new(
        "creep.burst_periods",
        REAL,
        "periods",
        PERIODS,
        "periods of the burst after its ramp (the ramp is excitation.ramp_periods)",
    ),
    // [limits]
    Key::new(
        "limits.max_samples",
        Kind::Count,
        "-",
        Range::closed(1.0, 1e12),
        "recorded samples of one run (about 250 bytes each, 450 uncompressed): a run estimated at more (duration x recording rate) is refused, and one that reaches it stops there (exit 2)",
    ),
    Key::new(
        "limits.max_steps",
        Kind::Count,
        "-",
        Range::closed(1.0, 1e13),
        "integrator steps of one run: an oscillating run estimated at more (250 per excitation period) is refused, and any run that reaches it stops there (exit 2)",
    ),
    Key::new(
        "limits.max_scene_frames",
        Kind::Count,
        "-",
        Range::closed(1.0, 1e12),
        "/scene frames of one run (about 300 bytes each): a run with recording.scene that would write more (duration x frame rate) is refused",
    ),
    // [recording]
    Key::new(
        "recording.start_time_unix_s",
        Kind::Count,
        "s",
        // Up to 2105-12-11, so that a stamp's seconds, plus a run of up to 1e5 s, fit the
        // uint32 of Foxglove's time (the SDK's `Timestamp` on /scene and /tf).
        Range::closed(0.0, 4.29e9),
        "wall-clock time of t = 0 in seconds since 1970-01-01 UTC: log_time = this + simulated time (0: viewers show 1970 for t = 0)",
    ),
    Key::new(
        "recording.scene",
        Kind::Bool,
        "-",
        Range::FINITE,
        "add the /scene channel (foxglove.SceneUpdate): the chain animated in Foxglove's 3D panel",
    ),
    Key::new(
        "recording.scene_rate_hz",
        REAL,
        "Hz",
        Range::closed(1.0, 1e7),
        "frames of /scene per simulated second (taken from the recorded samples: at most their rate)",
    )
    .optional("20 per excitation period for a sine or chirp, 200 per second otherwise"),
    Key::new(
        "recording.scene_exaggeration",
        REAL,
        "-",
        Range::closed(1.0, 1e9),
        "magnification of the displacements in /scene (bodies in mm, motions in nm to um)",
    ),
    Key::new(
        "recording.encoding",
        Kind::Choice(&["protobuf", "json"]),
        "",
        NO_RANGE,
        "encoding of /state, /contact, /excitation and /scene: protobuf (a FileDescriptorSet per channel) or JSON (a JSON schema per channel)",
    ),
    Key::new(
        "recording.compression",
        Kind::Choice(&["zstd", "none"]),
        "",
        NO_RANGE,
        "how the file's chunks are stored: zstd, or uncompressed (the writer thread's CPU about halved, the file about 2.2 times larger)",
    ),
    // [population]
    Key::new(
        "population.samples",
        Kind::Count,
        "-",
        Range::closed(2.0, 1e6),
        "samples N of `rwsim population` (sobol: at most 65536); with sensitivities N (d + 2) ears are evaluated",
    ),
    Key::new("population.seed", Kind::Count, "-", Range::closed(0.0, 9e18), "seed of the sampler and the bootstrap"),
    Key::new(
        "population.sampler",
        Kind::Choice(&["sobol", "lhs", "random"]),
        "",
        NO_RANGE,
        "how the points are drawn: scrambled Sobol sequence, Latin hypercube, independent uniforms",
    ),
    Key::new(
        "population.frequencies_hz",
        Kind::RealList,
        "Hz",
        FREQ,
        "frequencies at which L_eq,max and F_e,ad (and the onset ratio) are reported",
    ),
    Key::new(
        "population.threshold_db",
        REAL,
        "dB SPL",
        Range::closed(0.0, 200.0),
        "a sample whose L_eq,max is below this at a frequency counts as at risk of lift-off there",
    ),
    Key::new(
        "population.time_domain",
        Kind::Bool,
        "-",
        NO_RANGE,
        "also the nonlinear onset ratio at frequencies_hz (the liftoff onset search per sample; slow)",
    ),
    Key::new(
        "population.sensitivities",
        Kind::Bool,
        "-",
        NO_RANGE,
        "first-order and total Sobol indices of every varied key (Saltelli design, independent keys)",
    ),
    Key::new(
        "population.bootstrap",
        Kind::Count,
        "-",
        Range::closed(0.0, 1e5),
        "bootstrap resamples for the indices' 95 % intervals",
    ),
    Key::new(
        "population.vary",
        Kind::Tables,
        "",
        NO_RANGE,
        "the varied keys, e.g. [{key = \"ear.c_tm_n_per_m\", distribution = \"lognormal\", median = 300, gsd = 1.3}]",
    ),
    Key::new(
        "population.vary[].key",
        Kind::Text,
        "",
        NO_RANGE,
        "a scalar scenario key, as for --set",
    ),
    Key::new(
        "population.vary[].distribution",
        Kind::Choice(&["normal", "lognormal", "uniform", "triangular"]),
        "",
        NO_RANGE,
        "\"normal\" (mean, sd), \"lognormal\" (median, gsd), \"uniform\" (low, high) or \"triangular\" (low, mode, high)",
    ),
    Key::new("population.vary[].mean", REAL, "key's", Range::FINITE, "mean of a normal"),
    Key::new("population.vary[].sd", REAL, "key's", Range::NON_NEGATIVE, "standard deviation of a normal"),
    Key::new("population.vary[].median", REAL, "key's", Range::POSITIVE, "median of a lognormal"),
    Key::new("population.vary[].gsd", REAL, "-", Range::closed(1.0, 100.0), "geometric standard deviation of a lognormal"),
    Key::new("population.vary[].low", REAL, "key's", Range::FINITE, "lower end (uniform, triangular) or truncation (normal, lognormal)"),
    Key::new("population.vary[].high", REAL, "key's", Range::FINITE, "upper end (uniform, triangular) or truncation (normal, lognormal)"),
    Key::new("population.vary[].mode", REAL, "key's", Range::FINITE, "mode of a triangular"),
    Key::new(
        "population.correlations",
        Kind::Tables,
        "",
        NO_RANGE,
        "rank correlations between varied keys, e.g. [{a = \"ear.c_tm_n_per_m\", b = \"annular_ligament.stiffness_n_per_m\", rank = 0.5}]",
    ),
    Key::new("population.correlations[].a", Kind::Text, "", NO_RANGE, "one varied key"),
    Key::new("population.correlations[].b", Kind::Text, "", NO_RANGE, "the other varied key"),
    Key::new(
        "population.correlations[].rank",
        REAL,
        "-",
        Range::open(-1.0, 1.0),
        "their Spearman rank correlation",
    ),
    // [calibrate]
    Key::new(
        "calibrate.quantity",
        Kind::Choice(&[
            "y_s_abs_m",
            "g_act_abs_m_per_n",
            "g_f_abs",
            "g_io_rev_abs",
            "stapes_velocity_per_pressure_m_per_s_per_pa",
        ]),
        "",
        NO_RANGE,
        "the measured per-frequency quantity (a field of freq --json), in its unit in the data's magnitude column; stapes_velocity_per_pressure_m_per_s_per_pa (forward): |V_s/P_ec| in (m/s)/Pa, a phase_deg column in degrees with time dependence e^(+i omega t) (docs/MODEL.md)",
    ),
    Key::new("calibrate.band_hz", Kind::Pair, "Hz", FREQ, "band of the data that is fitted"),
    Key::new(
        "calibrate.phase_weight",
        REAL,
        "-",
        Range::closed(0.0, 1e3),
        "weight of a phase residual (rad) against a log-magnitude residual (natural log)",
    ),
    Key::new(
        "calibrate.starts",
        Kind::Count,
        "-",
        Range::closed(1.0, 1000.0),
        "starts of the fit: the given start, then Sobol points within the bounds",
    ),
    Key::new("calibrate.seed", Kind::Count, "-", Range::closed(0.0, 9e18), "seed of the starts"),
    Key::new(
        "calibrate.keys",
        Kind::Tables,
        "",
        NO_RANGE,
        "the fitted keys, e.g. [{key = \"annular_ligament.stiffness_n_per_m\", low = 50, high = 5000}]",
    ),
    Key::new("calibrate.keys[].key", Kind::Text, "", NO_RANGE, "a scalar scenario key, as for --set"),
    Key::new("calibrate.keys[].low", REAL, "key's", Range::FINITE, "lower bound"),
    Key::new("calibrate.keys[].high", REAL, "key's", Range::FINITE, "upper bound (> low)"),
    Key::new("calibrate.keys[].start", REAL, "key's", Range::FINITE, "start value (default: geometric mean of positive bounds, else the midpoint)"),
    // [design]
    Key::new(
        "design.preload_n",
        Kind::Pair,
        "N",
        Range::closed(1e-9, 1.0),
        "initial preloads searched by `rwsim design`, log-spaced (low < high)",
    ),
    Key::new("design.points", Kind::Count, "-", Range::closed(2.0, 1000.0), "grid points of the preload search"),
    Key::new(
        "design.suspension_stiffness_n_per_m",
        LIST,
        "N/m",
        STIFFNESS,
        "the suspension stiffnesses compared, one design each, strictly increasing",
    )
    .paper("Section 6.3: 10 N/m implanted, 1000 N/m stiff"),
    Key::new(
        "design.target_db",
        REAL,
        "dB SPL",
        Range::closed(0.0, 200.0),
        "L_eq,max must stay at or above this over analysis.band_hz",
    ),
    Key::new(
        "design.coverage",
        REAL,
        "-",
        Range::left_open(0.0, 1.0),
        "share of the ears (with [population]) that must meet target_db",
    ),
    Key::new(
        "design.long_term",
        Kind::Bool,
        "-",
        NO_RANGE,
        "judge the coverage after the RWM's creep (the relaxed equilibrium under the held infeed), not only at implantation",
    ),
    Key::new("design.low_freq_hz", REAL, "Hz", FREQ, "frequency of the output-loss requirement"),
    Key::new(
        "design.max_output_loss_db",
        REAL,
        "dB",
        Range::closed(0.0, 200.0),
        "largest loss of |y_s/F_e| at low_freq_hz, at implantation, against the lowest preload searched with the most compliant suspension",
    ),
    Key::new(
        "design.implantation",
        Kind::Choice(&["quick", "relaxed"]),
        "",
        NO_RANGE,
        "the preload put on quickly against the RWM's relaxation (then the infeed is held and it creeps), or relaxed",
    ),
];
