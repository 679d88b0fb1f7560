//! `/quadsim/state` in protobuf: the message `quadsim.State`, one `double`
//! field per channel of the run's [`Layout`], named as the channel and
//! numbered 1, 2, ... in file order, each field's unit and meaning in its
//! leading comment. Its schema is a `FileDescriptorSet` built from the
//! layout (a run's telemetry channels are its controller's, so the message
//! is not a fixed Rust type).
//!
//! Values are written as proto3 writes them: every field but those equal
//! to `+0.0` (the default a decoder fills in), so a decoded message gives
//! every channel back bit for bit, NaN and infinities included (protobuf
//! has them; JSON has not).

use std::sync::Arc;

use prost::Message;
use prost_types::field_descriptor_proto::{Label, Type};
use prost_types::source_code_info::Location;
use prost_types::{
    DescriptorProto, FieldDescriptorProto, FileDescriptorProto, FileDescriptorSet, SourceCodeInfo,
};

use super::STATE_SCHEMA_NAME;
use quad_sim::channels::Layout;

/// The `.proto` file the schema declares `quadsim.State` in.
pub const STATE_PROTO_FILE: &str = "quadsim/State.proto";

/// A channel name that is not a protobuf field name (letters, digits and
/// `_`, not starting with a digit).
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error(
    "channel `{0}` is not a protobuf field name (letters, digits, `_`); \
     write the file with output.mcap_encoding = \"json\""
)]
pub struct FieldNameError(pub String);

fn is_field_name(name: &str) -> bool {
    let mut chars = name.chars();
    chars
        .next()
        .is_some_and(|c| c.is_ascii_alphabetic() || c == '_')
        && chars.all(|c| c.is_ascii_alphanumeric() || c == '_')
}

/// The schema of `quadsim.State` for `layout`: an encoded
/// `FileDescriptorSet` of one file, [`STATE_PROTO_FILE`].
///
/// # Errors
///
/// [`FieldNameError`] naming the first channel whose name is not a field
/// name.
pub fn state_descriptor(layout: &Layout) -> Result<Vec<u8>, FieldNameError> {
    let mut fields = Vec::with_capacity(layout.width());
    let mut locations = Vec::with_capacity(layout.width());
    for (k, c) in layout.channels().enumerate() {
        if !is_field_name(c.name) {
            return Err(FieldNameError(c.name.to_owned()));
        }
        let number = k as i32 + 1;
        fields.push(FieldDescriptorProto {
            name: Some(c.name.to_owned()),
            number: Some(number),
            label: Some(Label::Optional as i32),
            r#type: Some(Type::Double as i32),
            json_name: Some(c.name.to_owned()),
            ..FieldDescriptorProto::default()
        });
        // message_type = 4, message 0, field = 2, field k.
        locations.push(Location {
            path: vec![4, 0, 2, k as i32],
            span: vec![0, 0, 0],
            leading_comments: Some(format!(" {} [{}]\n", c.doc, c.unit)),
            ..Location::default()
        });
    }
    let (package, message) = STATE_SCHEMA_NAME
        .split_once('.')
        .expect("the schema name is package.Message");
    let file = FileDescriptorProto {
        name: Some(STATE_PROTO_FILE.to_owned()),
        package: Some(package.to_owned()),
        message_type: vec![DescriptorProto {
            name: Some(message.to_owned()),
            field: fields,
            ..DescriptorProto::default()
        }],
        syntax: Some("proto3".to_owned()),
        source_code_info: Some(SourceCodeInfo {
            location: locations,
        }),
        ..FileDescriptorProto::default()
    };
    Ok(FileDescriptorSet { file: vec![file] }.encode_to_vec())
}

/// The [`foxglove::Schema`] of `quadsim.State` for `layout`.
///
/// # Errors
///
/// [`FieldNameError`], as [`state_descriptor`].
pub fn state_schema_protobuf(layout: &Layout) -> Result<foxglove::Schema, FieldNameError> {
    Ok(foxglove::Schema::new(
        STATE_SCHEMA_NAME,
        "protobuf",
        state_descriptor(layout)?,
    ))
}

/// Encodes rows of a layout as `quadsim.State` messages into a reused
/// buffer.
pub struct StateProto {
    /// Row index of field `k + 1`.
    order: Arc<[usize]>,
    buf: Vec<u8>,
}

impl StateProto {
    /// The encoder of rows of `layout`.
    pub fn new(layout: &Layout) -> Self {
        Self {
            order: layout.file_order().collect(),
            buf: Vec::with_capacity(9 * layout.width() + 16),
        }
    }

    /// The message of `row` (`layout.width()` values in row-index order).
    pub fn encode(&mut self, row: &[f64]) -> &[u8] {
        self.buf.clear();
        for (k, &i) in self.order.iter().enumerate() {
            let v = row[i];
            if v.to_bits() == 0 {
                continue;
            }
            // Field k + 1, wire type 1 (64-bit).
            prost::encoding::encode_varint(((k as u64 + 1) << 3) | 1, &mut self.buf);
            self.buf.extend_from_slice(&v.to_le_bytes());
        }
        &self.buf
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use quad_sim::channels::{CORE_COUNT, Channel};

    const TELEMETRY: [Channel; 1] = [Channel::new("s_a", "m/s", "telemetry")];

    #[test]
    fn the_schema_names_every_channel_in_file_order_as_a_double() {
        let layout = Layout::new(&TELEMETRY);
        let set = FileDescriptorSet::decode(&state_descriptor(&layout).unwrap()[..]).unwrap();
        let message = &set.file[0].message_type[0];
        assert_eq!(set.file[0].package(), "quadsim");
        assert_eq!(message.name(), "State");
        let names: Vec<&str> = message.field.iter().map(|f| f.name()).collect();
        assert_eq!(names, layout.names());
        for (k, f) in message.field.iter().enumerate() {
            assert_eq!(f.number(), k as i32 + 1);
            assert_eq!(f.r#type(), Type::Double);
        }
    }

    #[test]
    fn a_message_decodes_to_the_row_bit_for_bit() {
        let layout = Layout::new(&TELEMETRY);
        let mut row = vec![0.0; CORE_COUNT + 1];
        for (i, v) in row.iter_mut().enumerate() {
            *v = (i as f64 * 0.7).sin();
        }
        row[1] = f64::NAN;
        row[2] = -0.0;
        row[3] = f64::INFINITY;
        row[4] = 0.0;
        let mut encoder = StateProto::new(&layout);
        let mut data = encoder.encode(&row);
        let mut decoded = vec![0.0f64; layout.width()];
        while !data.is_empty() {
            let tag = prost::encoding::decode_varint(&mut data).unwrap();
            assert_eq!(tag & 7, 1);
            let (v, rest) = data.split_at(8);
            decoded[(tag >> 3) as usize - 1] = f64::from_le_bytes(v.try_into().unwrap());
            data = rest;
        }
        for (k, i) in layout.file_order().enumerate() {
            assert_eq!(decoded[k].to_bits(), row[i].to_bits(), "{k}");
        }
    }

    #[test]
    fn a_name_that_is_no_field_name_is_refused_naming_it() {
        const BAD: [Channel; 1] = [Channel::new("s-a", "1", "dash")];
        let e = state_descriptor(&Layout::new(&BAD)).unwrap_err();
        assert!(e.to_string().contains("`s-a`") && e.to_string().contains("mcap_encoding"));
    }
}
