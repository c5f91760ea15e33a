//! The `/tf` channel beside `/scene`: a `foxglove.FrameTransform` (Foxglove's official JSON
//! schema, `foxglove/FrameTransform.json` from `@foxglove/schemas` 2.1.0) that places the
//! scene's frame `rwsim` ([`super::scene::FRAME_ID`]) in the frame `world` by the identity,
//! p_world = R p_rwsim + t with t = 0 and R the quaternion (0, 0, 0, 1).
//!
//! A viewer's 3D panel follows a frame that some transform declares (the shipped layout's
//! `followTf` is `rwsim`); without one, Foxglove and Lichtblick report "No coordinate frames
//! found" and "Frame rwsim not found".

use serde_json::{json, Value};

/// The official schema of `foxglove.FrameTransform`.
pub const SCHEMA: &[u8] = include_bytes!("foxglove/FrameTransform.json");

/// The parent frame of [`super::scene::FRAME_ID`].
pub const PARENT_FRAME_ID: &str = "world";

/// The identity transform from `world` to the scene's frame at log time `log_time_ns` \[ns\].
pub fn transform(log_time_ns: u64) -> Value {
    json!({
        "timestamp": {"sec": log_time_ns / 1_000_000_000, "nsec": log_time_ns % 1_000_000_000},
        "parent_frame_id": PARENT_FRAME_ID,
        "child_frame_id": super::scene::FRAME_ID,
        "translation": {"x": 0.0, "y": 0.0, "z": 0.0},
        "rotation": {"x": 0.0, "y": 0.0, "z": 0.0, "w": 1.0},
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_transform_is_the_identity_in_the_official_schema() {
        let schema: Value = serde_json::from_slice(SCHEMA).unwrap();
        assert_eq!(schema["title"], "foxglove.FrameTransform");
        let t = transform(1_500_000_000);
        // Every field the schema names is there, and nothing else.
        let fields: Vec<&String> = schema["properties"].as_object().unwrap().keys().collect();
        let mut given: Vec<&String> = t.as_object().unwrap().keys().collect();
        given.sort();
        let mut wanted = fields.clone();
        wanted.sort();
        assert_eq!(given, wanted);
        assert_eq!(t["timestamp"], json!({"sec": 1, "nsec": 500_000_000}));
        // The identity: a unit quaternion with no rotation, no translation.
        let q = &t["rotation"];
        let norm: f64 = ["x", "y", "z", "w"]
            .iter()
            .map(|k| q[k].as_f64().unwrap().powi(2))
            .sum();
        assert_eq!((norm, q["w"].as_f64()), (1.0, Some(1.0)));
        assert_eq!(t["child_frame_id"], super::super::scene::FRAME_ID);
    }
}
