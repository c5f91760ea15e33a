//! The `/display` channel beside `/scene`: the quantities a viewer plots, in units its plots
//! can label. Written with every dense sample when `recording.scene = true` (a recording made
//! for a viewer), in the recording's encoding, beside the SI channels it is derived from:
//!
//! - `<contact>_lambda_un` = 1e6 `<contact>_lambda_n` (`/contact`) \[µN\];
//! - `<contact>_gap_nm` = 1e9 `<contact>_gap_m` (`/contact`) \[nm\];
//! - `fe_un` = 1e6 `fe_n` (`/excitation`) \[µN\];
//! - `y_s_nm`, `y_cf_nm`, `y_h_nm` = 1e9 times the absolute positions of `/state` \[nm\].
//!
//! Why: the Plot panel of Lichtblick 1.28 (and of Foxglove Studio, whose code it continues)
//! labels its y axis with `ticks.precision = 3`, so the automatic axis never spans less than
//! 0.001 of the plotted unit. A gap of a few µm or a force of a few mN, plotted in m or N, draws
//! as a flat line at 0 on a 0..0.001 axis. In nm and µN the same curves span tens to thousands
//! of units. Fixed y limits in the layout would suit one scenario only, and a user script in the
//! layout (the viewer's own derived topics) raises "User script output buffer exceeded" on any
//! recording longer than 100 of its batches. The SI channels stay the data; `/display` is a view
//! of them (as `/contact`'s `in_contact` is for the State Transitions panel).

use super::proto::flat::{Field, FlatSchema, Kind};
use super::schema::{ChannelDef, T_NUMBER};

/// Field number of the `k`-th display field (lambda, gap) of contact `c`: 2 + 2 c + k.
pub fn contact_number(c: usize, k: usize) -> u32 {
    2 + 2 * c as u32 + k as u32
}

/// Field number of `fe_un`.
pub const FE_NUMBER: u32 = 20;

/// Field number of the `j`-th position of [`POSITION_NAMES`]: 21 + j.
pub fn position_number(j: usize) -> u32 {
    21 + j as u32
}

/// The positions on `/display`, and the index of each in `/state`'s absolute positions
/// ([`super::schema::ABSOLUTE_NAMES`]: y_mi, y_s, y_cf, y_h, y_sm).
pub const POSITION_NAMES: [(&str, usize); 3] = [("y_s_nm", 1), ("y_cf_nm", 2), ("y_h_nm", 3)];

/// Newtons to micronewtons.
pub const UN_PER_N: f64 = 1e6;

/// Metres to nanometres.
pub const NM_PER_M: f64 = 1e9;

fn double(name: String, number: u32, description: String) -> Field {
    Field {
        name,
        number,
        kind: Kind::Double,
        description,
    }
}

/// The `/display` channel of a recording whose contacts are named `contacts`.
pub fn channel(contacts: &[&str], time_description: &str) -> ChannelDef {
    let mut fields = vec![double("t_s".into(), T_NUMBER, time_description.into())];
    for (c, n) in contacts.iter().enumerate() {
        fields.push(double(
            format!("{n}_lambda_un"),
            contact_number(c, 0),
            format!("{n} contact force lambda [µN] (/contact {n}_lambda_n times 1e6)"),
        ));
        fields.push(double(
            format!("{n}_gap_nm"),
            contact_number(c, 1),
            format!("{n} gap [nm] (/contact {n}_gap_m times 1e9)"),
        ));
    }
    fields.push(double(
        "fe_un".into(),
        FE_NUMBER,
        "actuator force F_e [µN] (/excitation fe_n times 1e6)".into(),
    ));
    for (j, (name, _)) in POSITION_NAMES.iter().enumerate() {
        let si = name.trim_end_matches("_nm");
        fields.push(double(
            name.to_string(),
            position_number(j),
            format!("absolute position {si} [nm] (/state {si}_m times 1e9)"),
        ));
    }
    let flat = FlatSchema {
        name: "Display",
        description: "the plotted quantities in units a viewer's plot labels: forces in µN, positions and gaps in nm (derived from /contact, /excitation and /state)".into(),
        fields,
    };
    super::schema::flat_channel("/display", "rwsim.Display", flat)
}

/// The values of one `/display` message in the order of [`channel`]'s fields after `t_s`:
/// per contact (lambda \[N\], gap \[m\]) scaled, then F_e \[N\], then the absolute positions
/// `absolute` \[m\] of `/state` picked by [`POSITION_NAMES`].
pub fn values(contacts: &[(f64, f64)], fe_n: f64, absolute: &[f64; 5]) -> ([f64; 8], usize) {
    let mut v = [0.0; 8];
    let mut n = 0;
    for &(lambda_n, gap_m) in contacts {
        v[n] = lambda_n * UN_PER_N;
        v[n + 1] = gap_m * NM_PER_M;
        n += 2;
    }
    v[n] = fe_n * UN_PER_N;
    n += 1;
    for (_, i) in POSITION_NAMES {
        v[n] = absolute[i] * NM_PER_M;
        n += 1;
    }
    (v, n)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_display_fields_are_the_si_values_in_nm_and_micronewtons() {
        // 2.5 mN and 3 µm; F_e 0.1 mN; y_s 12 nm, y_cf 4 µm, y_h -0.2 mm.
        let (v, n) = values(
            &[(2.5e-3, 3e-6), (0.0, 1e-4)],
            1e-4,
            &[0.0, 12e-9, 4e-6, -2e-4, 0.0],
        );
        let want = [2500.0, 3000.0, 0.0, 1e5, 100.0, 12.0, 4000.0, -2e5];
        assert_eq!(n, 8);
        for (a, b) in v.iter().zip(want) {
            assert!((a - b).abs() <= 1e-9 * b.abs().max(1.0), "{a} vs {b}");
        }
    }

    #[test]
    fn the_schema_names_each_value_in_order_with_its_unit() {
        let d = channel(&["rwm"], "time [s]");
        let f = &d.flat.as_ref().unwrap().fields;
        let names: Vec<&str> = f.iter().map(|f| f.name.as_str()).collect();
        assert_eq!(
            names,
            [
                "t_s",
                "rwm_lambda_un",
                "rwm_gap_nm",
                "fe_un",
                "y_s_nm",
                "y_cf_nm",
                "y_h_nm"
            ]
        );
        let numbers: Vec<u32> = f.iter().map(|f| f.number).collect();
        assert_eq!(numbers, [1, 2, 3, 20, 21, 22, 23]);
        for f in &f[1..] {
            assert!(
                f.description.contains("[µN]") || f.description.contains("[nm]"),
                "{}",
                f.description
            );
        }
    }
}
