//! One writer of the dense channels (`/state`, `/contact`, `/excitation`, `/display`) for both
//! encodings, driven by each channel's [`FlatSchema`]: a message is `t_s` and one [`Cell`] per
//! further field of the schema, in the schema's order.
//!
//! - protobuf: every field as declared, `t_s` then each cell under its field number, a 0 too
//!   ([`wire`]); where every field is a `double` (`/state`, `/excitation`, `/display`) the
//!   message has a fixed layout, so it is a template (the message of zeros, encoded once)
//!   copied and its values patched in at their offsets;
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
    /// Where every field is a `double`: the protobuf message with every value 0, and the
    /// offset of each value in it (`t_s` first, then the fields in order) \[bytes\].
    template: Option<(Vec<u8>, Vec<usize>)>,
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
        let template = fields.iter().all(|f| f.2 == Kind::Double).then(|| {
            let mut zeros = Vec::new();
            let mut offsets = Vec::with_capacity(fields.len() + 1);
            for number in std::iter::once(T_NUMBER).chain(fields.iter().map(|f| f.1)) {
                wire::double(&mut zeros, number, 0.0);
                offsets.push(zeros.len() - 8);
            }
            (zeros, offsets)
        });
        Self { fields, template }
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
                if let Some((zeros, offsets)) = &self.template {
                    if cells.iter().all(|c| matches!(c, Cell::Num(_))) {
                        let start = buf.len();
                        buf.extend_from_slice(zeros);
                        let message = &mut buf[start..];
                        let values = cells.iter().map(|c| match c {
                            Cell::Num(v) => *v,
                            Cell::Text(_) => 0.0,
                        });
                        for (&at, v) in offsets.iter().zip(std::iter::once(t_s).chain(values)) {
                            message[at..at + 8].copy_from_slice(&v.to_le_bytes());
                        }
                        return;
                    }
                }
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

    /// The template of an all-double message (keys of one and two bytes: numbers below and
    /// above 15) patched in place is the field-by-field wire encoding, also appended after
    /// bytes already in the buffer.
    #[test]
    fn an_all_double_message_from_its_template_is_its_wire_encoding() {
        let f = |name: &str, number| Field {
            name: name.into(),
            number,
            kind: Kind::Double,
            description: String::new(),
        };
        let numbers = [2u32, 3, 15, 16, 17, 300];
        let schema = FlatSchema {
            name: "State",
            description: String::new(),
            fields: std::iter::once(f("t_s", 1))
                .chain(numbers.iter().map(|&n| f(&format!("x{n}"), n)))
                .collect(),
        };
        let d = Dense::of(&schema);
        assert!(d.template.is_some());
        let values = [1.5, -0.0, 1e-300, f64::MAX, -2.25, 7.0];
        let cells: Vec<Cell> = values.iter().map(|&v| Cell::Num(v)).collect();
        let mut buf = vec![0xEE; 3];
        d.encode(Encoding::Protobuf, 0.125, &cells, &mut buf);
        let mut want = vec![0xEE; 3];
        want.push(1 << 3 | 1);
        want.extend(0.125f64.to_le_bytes());
        for (&n, v) in numbers.iter().zip(values) {
            // The key's varint: 7 bits a byte, low group first.
            let key = n << 3 | 1;
            if key < 0x80 {
                want.push(key as u8);
            } else {
                want.extend([(key as u8 & 0x7f) | 0x80, (key >> 7) as u8]);
            }
            want.extend(v.to_le_bytes());
        }
        assert_eq!(buf, want);
    }
}
