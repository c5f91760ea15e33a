//! The paper's reference data (Heckeler & Eiber 2017), in one place.
//!
//! Every default of a scenario and every paper-derived test value starts here; nothing else
//! retypes these numbers. SI units throughout.

/// Table 1: Kelvin-model parameters of the RWM for six load steps (ball indenter, 1 mm).
pub mod table1 {
    /// c1 of steps 1..6 \[N/m\] (parallel spring of the Kelvin model).
    pub const C1_N_PER_M: [f64; 6] = [21.0, 28.0, 51.0, 63.0, 93.0, 118.0];
    /// c2 of steps 1..6 \[N/m\] (Maxwell-branch spring).
    pub const C2_N_PER_M: [f64; 6] = [48.0, 77.0, 109.0, 166.0, 241.0, 348.0];
    /// d2 of steps 1..6 \[N s/m\] (Maxwell-branch damper).
    pub const D2_NS_PER_M: [f64; 6] = [41.0, 55.0, 51.0, 82.0, 112.0, 134.0];
    /// tau of steps 1..6 as printed \[s\] (Eq. 7: tau = d2/c2, rounded by the paper).
    pub const TAU_S: [f64; 6] = [0.85, 0.72, 0.47, 0.50, 0.46, 0.39];
    /// Displacement reached per load step \[m\] (reference calibration: y_k = k * 19.2 um).
    pub const STEP_DISPLACEMENT_M: f64 = 19.2e-6;
    /// Pressure-load factor of the implanted RWM on the volume coordinate (Section 3).
    pub const LOAD_FACTOR: f64 = 12.0;
}

/// Table 2: the simplified human ear.
pub mod table2 {
    /// Mass of the malleus-incus complex \[kg\].
    pub const M_MI_KG: f64 = 18e-6;
    /// Mass of the stapes \[kg\].
    pub const M_S_KG: f64 = 3.4e-6;
    /// Mass of the cochlear fluid \[kg\].
    pub const M_CF_KG: f64 = 66e-6;
    /// Tympanic membrane stiffness \[N/m\].
    pub const C_TM_N_PER_M: f64 = 300.0;
    /// Tympanic membrane damping \[N s/m\].
    pub const D_TM_NS_PER_M: f64 = 0.1;
    /// Incudo-stapedial joint stiffness \[N/m\].
    pub const C_IS_N_PER_M: f64 = 4000.0;
    /// Incudo-stapedial joint damping \[N s/m\].
    pub const D_IS_NS_PER_M: f64 = 0.05;
    /// Annular ring (ligament) small-signal stiffness \[N/m\].
    pub const C_AR_N_PER_M: f64 = 1000.0;
    /// Annular ring damping \[N s/m\].
    pub const D_AR_NS_PER_M: f64 = 0.3;
    /// RWM stiffness of the forward model \[N/m\] (= 12 (21 + 48), Table 1 step 1).
    pub const C_RW_N_PER_M: f64 = 828.0;
    /// RWM damping \[N s/m\].
    pub const D_RW_NS_PER_M: f64 = 1e-6;
    /// Hydraulic transmission ratio A_ow / A_rw (reference calibration, Eq. 12).
    pub const I_H: f64 = 1.833;
    /// Calibrated effective tympanic-membrane area \[m^2\] (docs/MODEL.md, "Configurations").
    pub const A_TM_M2: f64 = 110.3e-6;
    /// Reference sound pressure \[Pa\] (0 dB SPL, RMS).
    pub const P_REF_PA: f64 = 20e-6;
    /// Level of the normal stapes response y_s,n \[dB SPL\] (Eq. 14).
    pub const NORMAL_LEVEL_DB: f64 = 60.0;
    /// Annular-ligament nonlinearity scale y0 \[m\] (reference calibration, docs/MODEL.md, "The annular ligament").
    pub const AR_Y0_M: f64 = 3.686e-6;
}

/// Table 3: the Floating Mass Transducer, cable length 50 mm.
pub mod table3 {
    /// Housing mass \[kg\].
    pub const M_H_KG: f64 = 16e-6;
    /// Seismic mass \[kg\].
    pub const M_SM_KG: f64 = 6e-6;
    /// Inner stiffness \[N/m\].
    pub const C_I_N_PER_M: f64 = 400.0;
    /// Inner damping \[N s/m\].
    pub const D_I_NS_PER_M: f64 = 8.4e-6;
    /// Transducer constant \[N/V\].
    pub const K_UF_N_PER_V: f64 = 2.2e-3;
    /// Suspension stiffness at the reference cable length \[N/m\].
    pub const C_SU_N_PER_M: f64 = 0.01;
    /// Suspension damping \[N s/m\].
    pub const D_SU_NS_PER_M: f64 = 4e-6;
    /// Reference cable length \[m\].
    pub const CABLE_LENGTH_M: f64 = 0.05;
    /// Implanted suspension stiffness (l_c = 5 mm) \[N/m\] (Section 6.2).
    pub const C_SU_IMPLANTED_N_PER_M: f64 = 10.0;
}
