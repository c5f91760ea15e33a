//! One writer of the dense channels (`/state`, `/contact`, `/excitation`, `/display`) for both
//! encodings, driven by each channel's [`FlatSchema`]: a message is `t_s` and one [`Cell`] per
//! further field of the schema, in the schema's order.
//!
//! - protobuf: every field as declared, `t_s` then each cell under its field number, a 0 too
//!   ([`wire`]);
//! - JSON: one object, `t_s` first, then the text fields (a contact's mode), then the numbers,
//!   each in the schema's order, under the field's name (the form of earlier versions, byte for
//!   byte).

use super::proto::flat::{FlatSchema, Kind};
use super::proto::{wire, Encoding};
use super::schema::T_NUMBER;

/// One field's value in a message.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Cell {
    /// A `double` field.
    Num(f64),
    /// A `string` field (a contact's mode).
    Text(&'static str),
}

/// The most fields a dense message has after `t_s` (`/state`: 13 states and 5 positions).
pub const MAX_CELLS: usize = 24;

/// A dense channel's fields after `t_s`: (name, number, kind), in the schema's order.
#[derive(Debug, Clone, PartialEq)]
pub struct Dense {
    fields: Vec<(String, u32, Kind)>,
}

impl Dense {
    /// The writer of the messages of `schema` (whose first field is `t_s`).
    pub fn of(schema: &FlatSchema) -> Self {
        debug_assert_eq!(schema.fields[0].name, "t_s");
        let fields: Vec<(String, u32, Kind)> = schema.fields[1..]
            .iter()
            .map(|f| (f.name.clone(), f.number, f.kind))
            .collect();
        assert!(
            fields.len() <= MAX_CELLS,
            "{} has too many fields",
            schema.name
        );
        Self { fields }
    }

    /// The number of cells a message takes.
    pub fn len(&self) -> usize {
        self.fields.len()
    }

    /// Whether the messages carry `t_s` alone.
    pub fn is_empty(&self) -> bool {
        self.fields.is_empty()
    }

    /// Appends to `buf` the message at `t_s` \[s\] with `cells` (one per field, in order).
    pub fn encode(&self, encoding: Encoding, t_s: f64, cells: &[Cell], buf: &mut Vec<u8>) {
        debug_assert_eq!(cells.len(), self.fields.len());
        match encoding {
            Encoding::Protobuf => {
                wire::double(buf, T_NUMBER, t_s);
                for ((_, number, _), cell) in self.fields.iter().zip(cells) {
                    match *cell {
                        Cell::Num(v) => wire::double(buf, *number, v),
                        Cell::Text(s) => wire::string(buf, *number, s),
                    }
                }
            }
            Encoding::Json => {
                let message = Json {
                    t_s,
                    fields: &self.fields,
                    cells,
                };
                serde_json::to_writer(buf, &message).expect("a flat message encodes");
            }
        }
    }
}

/// A message as the JSON encoding writes it.
struct Json<'a> {
    t_s: f64,
    fields: &'a [(String, u32, Kind)],
    cells: &'a [Cell],
}

impl serde::Serialize for Json<'_> {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeMap;
        let mut m = s.serialize_map(Some(self.cells.len() + 1))?;
        m.serialize_entry("t_s", &self.t_s)?;
        let named = || self.fields.iter().map(|f| f.0.as_str()).zip(self.cells);
        for (name, cell) in named() {
            if let Cell::Text(t) = cell {
                m.serialize_entry(name, t)?;
            }
        }
        for (name, cell) in named() {
            if let Cell::Num(v) = cell {
                m.serialize_entry(name, v)?;
            }
        }
        m.end()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::record::proto::flat::Field;

    fn schema() -> FlatSchema {
        let f = |name: &str, number, kind| Field {
            name: name.into(),
            number,
            kind,
            description: String::new(),
        };
        FlatSchema {
            name: "Contact",
            description: String::new(),
            fields: vec![
                f("t_s", 1, Kind::Double),
                f("rwm_mode", 2, Kind::String),
                f("rwm_lambda_n", 3, Kind::Double),
                f("wall_mode", 6, Kind::String),
                f("wall_lambda_n", 7, Kind::Double),
            ],
        }
    }

    const CELLS: [Cell; 4] = [
        Cell::Text("contact"),
        Cell::Num(0.5),
        Cell::Text("separated"),
        Cell::Num(0.0),
    ];

    #[test]
    fn json_puts_the_text_fields_first_each_group_in_the_schemas_order() {
        let mut buf = Vec::new();
        Dense::of(&schema()).encode(Encoding::Json, 0.25, &CELLS, &mut buf);
        assert_eq!(
            String::from_utf8(buf).unwrap(),
            r#"{"t_s":0.25,"rwm_mode":"contact","wall_mode":"separated","rwm_lambda_n":0.5,"wall_lambda_n":0.0}"#
        );
    }

    #[test]
    fn protobuf_writes_every_field_under_its_number_in_the_schemas_order() {
        let mut buf = Vec::new();
        Dense::of(&schema()).encode(Encoding::Protobuf, 0.25, &CELLS, &mut buf);
        let mut want = Vec::new();
        // key = number << 3 | wire type (1: 8 bytes, 2: length-delimited).
        want.push(1 << 3 | 1);
        want.extend(0.25f64.to_le_bytes());
        want.extend([2 << 3 | 2, 7]);
        want.extend(b"contact");
        want.push(3 << 3 | 1);
        want.extend(0.5f64.to_le_bytes());
        want.extend([6 << 3 | 2, 9]);
        want.extend(b"separated");
        want.push(7 << 3 | 1);
        want.extend(0.0f64.to_le_bytes());
        assert_eq!(buf, want);
    }
}
