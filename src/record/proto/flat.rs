//! The schema of a flat channel (`/state`, `/contact`, `/excitation`, `/display`) as MCAP's
//! well-known `protobuf` schema encoding wants it: a `google.protobuf.FileDescriptorSet`
//! holding one file, `rwsim/<Name>.proto` (proto3, package `rwsim`), with one message
//! `rwsim.<Name>` of `double` and `string` fields. Each field's description, with its unit,
//! is the field's leading comment in the descriptor's source info, which points into
//! [`FlatSchema::proto_text`], the same file as text.

use prost::Message;
use prost_types::field_descriptor_proto::{Label, Type};
use prost_types::source_code_info::Location;
use prost_types::{
    DescriptorProto, FieldDescriptorProto, FileDescriptorProto, FileDescriptorSet, SourceCodeInfo,
};

/// A field's protobuf type.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    /// `double`.
    Double,
    /// `string`.
    String,
}

/// One field of a flat message.
#[derive(Debug, Clone, PartialEq)]
pub struct Field {
    /// Name (the JSON encoding's key, the same message path in Foxglove).
    pub name: String,
    /// Field number (fixed per quantity, so that recordings of different models agree).
    pub number: u32,
    /// Type.
    pub kind: Kind,
    /// Meaning and unit.
    pub description: String,
}

/// A flat message's schema.
#[derive(Debug, Clone, PartialEq)]
pub struct FlatSchema {
    /// The message's name in package `rwsim` (`State`).
    pub name: &'static str,
    /// What a message is.
    pub description: String,
    /// Its fields, in declaration order.
    pub fields: Vec<Field>,
}

/// The `.proto` text of a flat message and where its declarations are (line indices).
struct Layout {
    lines: Vec<String>,
    message_line: usize,
    field_lines: Vec<usize>,
}

impl Kind {
    /// The type's name in `.proto` text.
    fn proto_name(self) -> &'static str {
        match self {
            Self::Double => "double",
            Self::String => "string",
        }
    }
}

/// A comment as protoc records it: each line with its leading space and newline.
fn comment(text: &str) -> String {
    text.lines().map(|l| format!(" {l}\n")).collect()
}

impl FlatSchema {
    /// `rwsim.<name>`: the MCAP schema name.
    pub fn full_name(&self) -> String {
        format!("rwsim.{}", self.name)
    }

    /// The file as `.proto` text, one declaration per line, each after its comment.
    pub fn proto_text(&self) -> String {
        self.layout().lines.into_iter().map(|l| l + "\n").collect()
    }

    /// The lines of [`Self::proto_text`], with where the message and each field are declared.
    fn layout(&self) -> Layout {
        let mut lines = vec![
            "syntax = \"proto3\";".to_string(),
            "package rwsim;".to_string(),
        ];
        lines.extend(self.description.lines().map(|d| format!("// {d}")));
        let message_line = lines.len();
        lines.push(format!("message {} {{", self.name));
        let mut field_lines = Vec::new();
        for f in &self.fields {
            lines.extend(f.description.lines().map(|d| format!("  // {d}")));
            field_lines.push(lines.len());
            lines.push(format!(
                "  {} {} = {};",
                f.kind.proto_name(),
                f.name,
                f.number
            ));
        }
        lines.push("}".to_string());
        Layout {
            lines,
            message_line,
            field_lines,
        }
    }

    /// The serialized `FileDescriptorSet`: the channel's schema data.
    pub fn descriptor_set(&self) -> Vec<u8> {
        let Layout {
            lines,
            message_line,
            field_lines,
        } = self.layout();
        let mut location = vec![Location {
            path: vec![4, 0],
            span: vec![message_line as i32, 0, lines.len() as i32 - 1, 1],
            leading_comments: Some(comment(&self.description)),
            ..Default::default()
        }];
        let mut fields = Vec::new();
        for (i, (f, &at)) in self.fields.iter().zip(&field_lines).enumerate() {
            let t = match f.kind {
                Kind::Double => Type::Double,
                Kind::String => Type::String,
            };
            fields.push(FieldDescriptorProto {
                name: Some(f.name.clone()),
                number: Some(f.number as i32),
                label: Some(Label::Optional as i32),
                r#type: Some(t as i32),
                json_name: Some(f.name.clone()),
                ..Default::default()
            });
            location.push(Location {
                path: vec![4, 0, 2, i as i32],
                span: vec![at as i32, 2, lines[at].len() as i32],
                leading_comments: Some(comment(&f.description)),
                ..Default::default()
            });
        }
        FileDescriptorSet {
            file: vec![FileDescriptorProto {
                name: Some(format!("rwsim/{}.proto", self.name)),
                package: Some("rwsim".into()),
                message_type: vec![DescriptorProto {
                    name: Some(self.name.into()),
                    field: fields,
                    ..Default::default()
                }],
                source_code_info: Some(SourceCodeInfo { location }),
                syntax: Some("proto3".into()),
                ..Default::default()
            }],
        }
        .encode_to_vec()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn example() -> FlatSchema {
        FlatSchema {
            name: "Example",
            description: "an example".into(),
            fields: vec![
                Field {
                    name: "t_s".into(),
                    number: 1,
                    kind: Kind::Double,
                    description: "time [s]".into(),
                },
                Field {
                    name: "mode".into(),
                    number: 7,
                    kind: Kind::String,
                    description: "a mode".into(),
                },
            ],
        }
    }

    #[test]
    fn the_descriptor_declares_each_field_with_its_comment() {
        let s = example();
        let pool = prost_reflect::DescriptorPool::decode(s.descriptor_set().as_slice()).unwrap();
        let m = pool.get_message_by_name("rwsim.Example").unwrap();
        let f: Vec<(String, u32, String)> = m
            .fields()
            .map(|f| {
                let c = f
                    .field_descriptor_proto()
                    .json_name
                    .clone()
                    .unwrap_or_default();
                (f.name().to_string(), f.number(), c)
            })
            .collect();
        assert_eq!(
            f,
            [
                ("t_s".to_string(), 1, "t_s".to_string()),
                ("mode".to_string(), 7, "mode".to_string())
            ]
        );
        assert!(matches!(
            m.get_field_by_name("mode").unwrap().kind(),
            prost_reflect::Kind::String
        ));
        let file = &FileDescriptorSet::decode(s.descriptor_set().as_slice())
            .unwrap()
            .file[0];
        let locations = &file.source_code_info.as_ref().unwrap().location;
        let text: Vec<String> = s.proto_text().lines().map(String::from).collect();
        assert_eq!(
            locations[1].leading_comments.as_deref(),
            Some(" time [s]\n")
        );
        assert_eq!(text[locations[1].span[0] as usize], "  double t_s = 1;");
        assert_eq!(text[locations[2].span[0] as usize], "  string mode = 7;");
        assert_eq!(text[locations[0].span[0] as usize], "message Example {");
    }
}
