//! The opt-in `/scene` channel: the chain as simple primitives in a `foxglove.SceneUpdate`,
//! built as the Foxglove SDK's message type (`foxglove::messages`, crate `foxglove` 0.30), so
//! that Foxglove's 3D panel animates a run. The protobuf encoding is the SDK's (its schema is
//! the official descriptor set, byte for byte the one `@foxglove/schemas` 2.1.0 compiles to);
//! the JSON encoding ([`json`]) is the same message under Foxglove's official JSON schema
//! (`foxglove/SceneUpdate.json` from `@foxglove/schemas` 2.1.0).
//!
//! All bodies move along the scene's x axis, the model's y (towards the FMT). Each body is drawn
//! at a fixed schematic place plus its deviation from the preloaded equilibrium times the
//! exaggeration E (displacements are nanometres to micrometres, the bodies millimetres):
//! x = x_0 + E u. In the frame `rwsim` (metres):
//! - malleus-incus (x_0 = -6 mm) and stapes (-3 mm, u_s = u_cf / i_h), bone-coloured cubes
//!   joined by a line;
//! - the cochlea, a still translucent box from -2.5 mm to 0, and the RWM at 0, a thin disc;
//! - the FMT housing, a translucent cube whose face rests on the RWM at equilibrium, and the
//!   seismic mass, a sphere on a rail above it (x_0 = the housing's centre);
//! - the RWM contact, a sphere at the housing's face: green while in contact, red while
//!   separated; with a niche wall, its rim (grey; orange in contact) at the clearance;
//! - a text with E and the time.
//!
//! Every frame replaces the previous one (one entity, id `chain`, lifetime 0).

use crate::system::{state, Mode, TimeModel};
use foxglove::messages::{
    line_primitive, Color, CubePrimitive, Duration, KeyValuePair, LinePrimitive, Point3, Pose,
    Quaternion, SceneEntity, SceneUpdate, SpherePrimitive, TextPrimitive, Timestamp, Vector3,
};
use serde_json::Value;

/// The official JSON schema of `foxglove.SceneUpdate`.
pub const SCHEMA: &[u8] = include_bytes!("foxglove/SceneUpdate.json");

/// The frame every entity is drawn in.
pub const FRAME_ID: &str = "rwsim";

const MM: f64 = 1e-3;
/// Half the RWM disc's thickness \[m\].
const RWM_HALF_M: f64 = 0.05 * MM;
/// Housing length along x \[m\] (an FMT is about 2.3 mm long).
const HOUSING_LENGTH_M: f64 = 2.3 * MM;
/// Housing width \[m\] (about 1.6 mm in diameter).
const HOUSING_WIDTH_M: f64 = 1.6 * MM;

fn v3(x: f64, y: f64, z: f64) -> Option<Vector3> {
    Some(Vector3 { x, y, z })
}

fn pose(x: f64, y: f64, z: f64) -> Option<Pose> {
    Some(Pose {
        position: v3(x, y, z),
        orientation: Some(Quaternion {
            x: 0.0,
            y: 0.0,
            z: 0.0,
            w: 1.0,
        }),
    })
}

fn rgba(r: f64, g: f64, b: f64, a: f64) -> Color {
    Color { r, g, b, a }
}

fn cube(x: f64, size: [f64; 3], color: Color) -> CubePrimitive {
    cube_at([x, 0.0, 0.0], size, color)
}

fn cube_at(p: [f64; 3], size: [f64; 3], color: Color) -> CubePrimitive {
    CubePrimitive {
        pose: pose(p[0], p[1], p[2]),
        size: v3(size[0], size[1], size[2]),
        color: Some(color),
    }
}

fn sphere(p: [f64; 3], d: f64, color: Color) -> SpherePrimitive {
    SpherePrimitive {
        pose: pose(p[0], p[1], p[2]),
        size: v3(d, d, d),
        color: Some(color),
    }
}

fn line(points: &[[f64; 3]], color: Color) -> LinePrimitive {
    LinePrimitive {
        r#type: line_primitive::Type::LineStrip as i32,
        pose: pose(0.0, 0.0, 0.0),
        thickness: 2.0,
        scale_invariant: true,
        points: points
            .iter()
            .map(|p| Point3 {
                x: p[0],
                y: p[1],
                z: p[2],
            })
            .collect(),
        color: Some(color),
        colors: Vec::new(),
        indices: Vec::new(),
    }
}

/// One frame of the scene at `t_s` \[s\] (stamped `log_time_ns`), from the state `x` and the
/// contact modes, displacements magnified `exaggeration` times.
pub fn frame(
    tm: &TimeModel,
    t_s: f64,
    log_time_ns: u64,
    x: &[f64; state::N],
    modes: &[Mode],
    exaggeration: f64,
) -> SceneUpdate {
    let at = Layout::of(tm, x, exaggeration);
    let in_contact = modes.first() == Some(&Mode::Contact);
    let mut cubes = at.bodies();
    if let Some(w) = tm.model.niche_wall {
        cubes.extend(at.niche_rim(w.clearance_m, modes.get(1) == Some(&Mode::Contact)));
    }
    let mode = if in_contact { "contact" } else { "separated" };
    let texts = vec![TextPrimitive {
        pose: pose(-MM, 0.0, 2.5 * MM),
        billboard: true,
        font_size: 14.0,
        scale_invariant: true,
        color: Some(rgba(1.0, 1.0, 1.0, 1.0)),
        text: format!(
            "t = {:.4} ms   displacements x{exaggeration}   RWM {mode}",
            t_s * 1e3
        ),
    }];
    let kv = |key: &str, value: String| KeyValuePair {
        key: key.into(),
        value,
    };
    // `recording.start_time_unix_s` (at most 4.29e9 s) plus a run (at most 1e5 s) stays below
    // 2^32 s, the range of the stamp's seconds.
    let sec = u32::try_from(log_time_ns / 1_000_000_000).unwrap_or(u32::MAX);
    SceneUpdate {
        deletions: Vec::new(),
        entities: vec![SceneEntity {
            timestamp: Some(Timestamp::new(sec, (log_time_ns % 1_000_000_000) as u32)),
            frame_id: FRAME_ID.into(),
            id: "chain".into(),
            lifetime: Some(Duration::new(0, 0)),
            frame_locked: false,
            metadata: vec![
                kv("exaggeration", exaggeration.to_string()),
                kv(
                    "units",
                    "m; displacements magnified by the exaggeration".into(),
                ),
            ],
            arrows: Vec::new(),
            cubes,
            spheres: at.spheres(in_contact),
            cylinders: Vec::new(),
            lines: at.lines(),
            triangles: Vec::new(),
            texts,
            models: Vec::new(),
        }],
    }
}

/// The JSON form of a frame under Foxglove's JSON schema: the SDK's serde form, whose enums
/// are their names, with each enum as its number (the schema's `integer`); keys sorted.
pub fn json(frame: &SceneUpdate) -> Value {
    let mut v = serde_json::to_value(frame).expect("a scene frame serializes");
    for e in v["entities"].as_array_mut().into_iter().flatten() {
        for l in e["lines"].as_array_mut().into_iter().flatten() {
            let number = l["type"]
                .as_str()
                .and_then(line_primitive::Type::from_str_name)
                .map_or(0, |t| t as i32);
            l["type"] = number.into();
        }
    }
    v
}

/// The bone colour of the ossicles.
fn bone() -> Color {
    rgba(0.91, 0.86, 0.70, 1.0)
}

/// Where the bodies are drawn along the chain's axis \[m\], displacements magnified.
struct Layout {
    /// The magnification of displacements \[-\].
    e: f64,
    /// Malleus-incus centre.
    x_mi: f64,
    /// Stapes centre.
    x_s: f64,
    /// RWM centre.
    x_rwm: f64,
    /// The housing's face (on the RWM at equilibrium).
    x_face: f64,
    /// Housing centre.
    x_h: f64,
    /// Seismic mass centre.
    x_sm: f64,
    /// Height of the seismic mass's rail.
    rail_z: f64,
}

impl Layout {
    fn of(tm: &TimeModel, x: &[f64; state::N], e: f64) -> Self {
        let u_s = x[state::CF] / tm.model.ear.chain.i_h;
        let x_face = RWM_HALF_M + e * x[state::H];
        Self {
            e,
            x_mi: -6.0 * MM + e * x[state::MI],
            x_s: -3.0 * MM + e * u_s,
            x_rwm: e * x[state::CF],
            x_face,
            x_h: x_face + HOUSING_LENGTH_M / 2.0,
            x_sm: RWM_HALF_M + HOUSING_LENGTH_M / 2.0 + e * x[state::SM],
            rail_z: HOUSING_WIDTH_M / 2.0 + 0.6 * MM,
        }
    }

    /// Malleus-incus, stapes, cochlea, RWM and housing.
    fn bodies(&self) -> Vec<CubePrimitive> {
        vec![
            cube(self.x_mi, [2.0 * MM, 1.2 * MM, 1.2 * MM], bone()),
            cube(self.x_s, [0.6 * MM, 1.4 * MM, 1.4 * MM], bone()),
            cube(
                -1.25 * MM,
                [2.5 * MM, 3.0 * MM, 3.0 * MM],
                rgba(0.3, 0.5, 0.9, 0.2),
            ),
            cube(
                self.x_rwm,
                [2.0 * RWM_HALF_M, 2.6 * MM, 2.6 * MM],
                rgba(0.9, 0.5, 0.6, 0.9),
            ),
            cube(
                self.x_h,
                [HOUSING_LENGTH_M, HOUSING_WIDTH_M, HOUSING_WIDTH_M],
                rgba(0.75, 0.75, 0.8, 0.45),
            ),
        ]
    }

    /// The rim of the niche: the housing's face meets it at u_h = -clearance \[m\]; orange
    /// while `touching`.
    fn niche_rim(&self, clearance_m: f64, touching: bool) -> Vec<CubePrimitive> {
        let c = if touching {
            rgba(1.0, 0.55, 0.0, 1.0)
        } else {
            rgba(0.55, 0.55, 0.55, 1.0)
        };
        let x_w = RWM_HALF_M - self.e * clearance_m - 0.15 * MM;
        [-1.0, 1.0]
            .iter()
            .map(|y| {
                cube_at(
                    [x_w, y * (HOUSING_WIDTH_M / 2.0 + 0.1 * MM), 0.0],
                    [0.3 * MM, 0.6 * MM, 2.0 * MM],
                    c,
                )
            })
            .collect()
    }

    /// The seismic mass, and the contact point (green in contact, red separated).
    fn spheres(&self, in_contact: bool) -> Vec<SpherePrimitive> {
        let contact_color = if in_contact {
            rgba(0.1, 0.8, 0.2, 1.0)
        } else {
            rgba(0.9, 0.1, 0.1, 1.0)
        };
        vec![
            sphere(
                [self.x_sm, 0.0, self.rail_z],
                0.7 * MM,
                rgba(0.3, 0.3, 0.35, 1.0),
            ),
            sphere([self.x_face, 0.0, 0.0], 0.35 * MM, contact_color),
        ]
    }

    /// The incudostapedial link and the mass's suspension.
    fn lines(&self) -> Vec<LinePrimitive> {
        vec![
            line(
                &[
                    [self.x_mi + 1.0 * MM, 0.0, 0.0],
                    [self.x_s - 0.3 * MM, 0.0, 0.0],
                ],
                bone(),
            ),
            line(
                &[
                    [self.x_h, 0.0, HOUSING_WIDTH_M / 2.0],
                    [self.x_sm, 0.0, self.rail_z],
                ],
                rgba(0.3, 0.3, 0.35, 1.0),
            ),
        ]
    }
}
