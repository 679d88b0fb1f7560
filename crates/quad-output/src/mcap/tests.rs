//! The file reads back with the `mcap` reader: the topics, schemas and
//! message counts are as documented, and the JSON carries the logged
//! values bit for bit; the SDK's protobuf file holds the same messages, in
//! the SDK's types, and the same values.

use std::collections::HashMap;
use std::io::Cursor;

use super::json_file::write_with_workers;
use super::pose::{decimate, path_update_rows};
use super::*;
use quad_sim::channels::{
    CORE_COUNT, Channel, PITCH, PITCH_REF, ROLL, ROLL_REF, STATUS, T, U1, VZ, X, X_REF, Y, Y_REF,
    YAW, YAW_REF, Z, Z_REF,
};

const TELEMETRY: [Channel; 2] = [
    Channel::new("s_a", "m/s", "first telemetry channel"),
    Channel::new("s_b", "1", "second telemetry channel"),
];
const COUNT: usize = CORE_COUNT + 2;

/// A helical flight at 1 kHz: every channel a distinct function of time,
/// two telemetry channels.
pub(crate) fn helix_log(n: usize) -> Log {
    let mut log = Log::with_capacity(Layout::new(&TELEMETRY), n);
    for k in 0..n {
        let t = k as f64 * 1e-3;
        let mut row = [0.0; COUNT];
        for (i, v) in row.iter_mut().enumerate() {
            *v = (i as f64 * 0.37 + t).sin() * (1.0 + i as f64);
        }
        row[T] = t;
        row[X] = t.cos();
        row[Y] = t.sin();
        row[Z] = 0.5 * t;
        row[ROLL] = 0.1 * (3.0 * t).sin();
        row[PITCH] = -0.2 * (2.0 * t).cos();
        row[YAW] = wrap(t);
        row[X_REF] = 1.0;
        row[Y_REF] = 0.0;
        row[Z_REF] = 2.0;
        row[ROLL_REF] = 0.0;
        row[PITCH_REF] = 0.0;
        row[YAW_REF] = 0.5;
        row[STATUS] = (k % 4) as f64;
        log.push(&row);
    }
    log
}

fn wrap(a: f64) -> f64 {
    quad_sim::metrics::wrap_angle(a)
}

/// The JSON file of `log`.
fn to_bytes(log: &Log, options: &McapOptions) -> Vec<u8> {
    let mut cursor = Cursor::new(Vec::new());
    write_json_to(&mut cursor, log, options).unwrap();
    cursor.into_inner()
}

/// The protobuf file of `log`, through the SDK.
fn to_protobuf(log: &Log, options: &McapOptions) -> Vec<u8> {
    write_protobuf_to(Cursor::new(Vec::new()), log, options)
        .unwrap()
        .into_inner()
}

/// Messages per topic, decoded as JSON, with their log times.
fn read_back(bytes: &[u8]) -> HashMap<String, Vec<(u64, serde_json::Value)>> {
    let mut topics: HashMap<String, Vec<(u64, serde_json::Value)>> = HashMap::new();
    for message in ::mcap::MessageStream::new(bytes).unwrap() {
        let message = message.unwrap();
        assert_eq!(message.channel.message_encoding, "json");
        let schema = message.channel.schema.as_ref().unwrap();
        assert_eq!(schema.encoding, "jsonschema");
        let value = serde_json::from_slice(&message.data).unwrap();
        topics
            .entry(message.channel.topic.clone())
            .or_default()
            .push((message.log_time, value));
    }
    topics
}

fn rotation_zyx(roll: f64, pitch: f64, yaw: f64) -> [[f64; 3]; 3] {
    let (sr, cr) = roll.sin_cos();
    let (sp, cp) = pitch.sin_cos();
    let (sy, cy) = yaw.sin_cos();
    let rz = [[cy, -sy, 0.0], [sy, cy, 0.0], [0.0, 0.0, 1.0]];
    let ry = [[cp, 0.0, sp], [0.0, 1.0, 0.0], [-sp, 0.0, cp]];
    let rx = [[1.0, 0.0, 0.0], [0.0, cr, -sr], [0.0, sr, cr]];
    let mul = |a: [[f64; 3]; 3], b: [[f64; 3]; 3]| {
        let mut c = [[0.0; 3]; 3];
        for i in 0..3 {
            for j in 0..3 {
                c[i][j] = (0..3).map(|k| a[i][k] * b[k][j]).sum();
            }
        }
        c
    };
    mul(mul(rz, ry), rx)
}

fn rotation_of_quaternion([x, y, z, w]: [f64; 4]) -> [[f64; 3]; 3] {
    [
        [
            1.0 - 2.0 * (y * y + z * z),
            2.0 * (x * y - z * w),
            2.0 * (x * z + y * w),
        ],
        [
            2.0 * (x * y + z * w),
            1.0 - 2.0 * (x * x + z * z),
            2.0 * (y * z - x * w),
        ],
        [
            2.0 * (x * z - y * w),
            2.0 * (y * z + x * w),
            1.0 - 2.0 * (x * x + y * y),
        ],
    ]
}

#[test]
fn quaternion_is_the_zyx_rotation() {
    for &(r, p, y) in &[
        (0.3, -0.2, 2.5),
        (-1.2, 1.4, -3.0),
        (3.1, -0.7, 0.1),
        (0.0, 0.0, 0.0),
    ] {
        let q = quaternion_zyx(r, p, y);
        assert!((q.iter().map(|v| v * v).sum::<f64>() - 1.0).abs() < 1e-15);
        let a = rotation_of_quaternion(q);
        let b = rotation_zyx(r, p, y);
        for i in 0..3 {
            for j in 0..3 {
                assert!(
                    (a[i][j] - b[i][j]).abs() < 1e-14,
                    "{r} {p} {y}: {a:?} vs {b:?}"
                );
            }
        }
    }
}

#[test]
fn topics_and_message_counts() {
    let log = helix_log(1000);
    let topics = read_back(&to_bytes(&log, &McapOptions::default()));
    let count = |t: &str| topics.get(t).map_or(0, Vec::len);
    assert_eq!(count(topics::TF), 1000);
    assert_eq!(count(topics::REFERENCE_POSE), 1000);
    assert_eq!(count(topics::STATE), 1000);
    assert_eq!(count(topics::REFERENCE_PATH), 1);
    assert_eq!(count(topics::PATH), 20);
    assert_eq!(topics.len(), 5);
}

#[test]
fn schemas_are_the_embedded_ones() {
    let bytes = to_bytes(&helix_log(10), &McapOptions::default());
    let summary = ::mcap::Summary::read(&bytes).unwrap().unwrap();
    let mut by_name: HashMap<String, Vec<u8>> = HashMap::new();
    for schema in summary.schemas.values() {
        by_name.insert(schema.name.clone(), schema.data.to_vec());
    }
    assert_eq!(
        by_name["foxglove.FrameTransform"],
        schemas::FRAME_TRANSFORM.as_bytes()
    );
    assert_eq!(
        by_name["foxglove.PoseInFrame"],
        schemas::POSE_IN_FRAME.as_bytes()
    );
    assert_eq!(
        by_name["foxglove.PosesInFrame"],
        schemas::POSES_IN_FRAME.as_bytes()
    );
    let state: serde_json::Value = serde_json::from_slice(&by_name[STATE_SCHEMA_NAME]).unwrap();
    assert_eq!(state["properties"].as_object().unwrap().len(), COUNT);
    assert_eq!(state["properties"]["z"]["type"], "number");
    let stats = summary.stats.unwrap();
    // 10 rows: 3 per row, the reference path, and `/path` at rows 1..=9.
    assert_eq!(stats.message_count, 10 * 3 + 1 + 9);
    assert_eq!(stats.message_end_time, 9_000_000);
}

#[test]
fn state_message_carries_every_channel_bit_for_bit() {
    let log = helix_log(300);
    let topics = read_back(&to_bytes(&log, &McapOptions::default()));
    let states = &topics[topics::STATE];
    for (k, (time, value)) in states.iter().enumerate() {
        let row = log.row(k).unwrap();
        assert_eq!(*time, (row[T] * 1e9).round() as u64);
        let object = value.as_object().unwrap();
        assert_eq!(object.len(), COUNT);
        // Every field of the layout, bit for bit.
        for (c, logged) in row.iter().enumerate() {
            let channel = log.layout().channel(c);
            let v = object[channel.name].as_f64().unwrap();
            assert_eq!(v.to_bits(), logged.to_bits(), "{} at row {k}", channel.name);
        }
    }
    // The schema lists the fields in file order.
    let schema: serde_json::Value = serde_json::from_str(&state_schema(log.layout())).unwrap();
    let required: Vec<&str> = schema["required"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_str().unwrap())
        .collect();
    assert_eq!(required, log.layout().names());
    let (_, sample) = &states[123];
    assert_eq!(sample["vz"].as_f64(), Some(log.row(123).unwrap()[VZ]));
    assert_eq!(sample["u1"].as_f64(), Some(log.row(123).unwrap()[U1]));
}

#[test]
fn transform_is_the_vehicle_pose() {
    let log = helix_log(500);
    let topics = read_back(&to_bytes(&log, &McapOptions::default()));
    let (time, tf) = &topics[topics::TF][250];
    let row = log.row(250).unwrap();
    assert_eq!(*time, 250_000_000);
    assert_eq!(tf["timestamp"]["sec"], 0);
    assert_eq!(tf["timestamp"]["nsec"], 250_000_000);
    assert_eq!(tf["parent_frame_id"], "world");
    assert_eq!(tf["child_frame_id"], "base_link");
    assert_eq!(tf["translation"]["x"].as_f64(), Some(row[X]));
    assert_eq!(tf["translation"]["z"].as_f64(), Some(row[Z]));
    let q = ["x", "y", "z", "w"].map(|k| tf["rotation"][k].as_f64().unwrap());
    assert_eq!(q, quaternion_zyx(row[ROLL], row[PITCH], row[YAW]));

    let (_, reference) = &topics[topics::REFERENCE_POSE][250];
    assert_eq!(reference["frame_id"], "world");
    assert_eq!(reference["pose"]["position"]["z"].as_f64(), Some(2.0));
    let q = ["x", "y", "z", "w"].map(|k| reference["pose"]["orientation"][k].as_f64().unwrap());
    assert_eq!(q, quaternion_zyx(0.0, 0.0, 0.5));
}

#[test]
fn paths_are_decimated_and_grow_to_the_last_row() {
    let log = helix_log(10_000);
    let options = McapOptions {
        max_path_poses: 2000,
        path_updates: 20,
        ..McapOptions::default()
    };
    let topics = read_back(&to_bytes(&log, &options));
    let paths = &topics[topics::PATH];
    assert_eq!(paths.len(), 20);
    let lens: Vec<usize> = paths
        .iter()
        .map(|(_, p)| p["poses"].as_array().unwrap().len())
        .collect();
    assert!(lens.windows(2).all(|w| w[0] < w[1]), "{lens:?}");
    assert!(*lens.last().unwrap() <= 2000, "{lens:?}");
    let (time, last) = paths.last().unwrap();
    assert_eq!(*time, 9_999_000_000);
    let end = &last["poses"].as_array().unwrap().last().unwrap()["position"];
    assert_eq!(end["z"].as_f64(), Some(log.row(9_999).unwrap()[Z]));

    let reference = &topics[topics::REFERENCE_PATH];
    assert_eq!(reference.len(), 1);
    assert_eq!(reference[0].0, 0);
    assert!(reference[0].1["poses"].as_array().unwrap().len() <= 2000);
}

#[test]
fn non_finite_values_never_reach_the_pose_topics() {
    let mut log = helix_log(100);
    let mut rows: Vec<Vec<f64>> = log.rows().map(<[f64]>::to_vec).collect();
    rows[40][X] = f64::NAN;
    rows[41][YAW_REF] = f64::INFINITY;
    log = Log::with_capacity(*log.layout(), rows.len());
    rows.iter().for_each(|r| log.push(r));
    let topics = read_back(&to_bytes(&log, &McapOptions::default()));
    assert_eq!(topics[topics::TF].len(), 99);
    assert_eq!(topics[topics::REFERENCE_POSE].len(), 99);
    assert_eq!(topics[topics::STATE].len(), 100);
    assert!(topics[topics::STATE][40].1["x"].is_null());
}

#[test]
fn decimation_and_compression_options() {
    let log = helix_log(1000);
    for compression in [Compression::None, Compression::Lz4, Compression::Zstd] {
        let options = McapOptions {
            decimation: 10,
            compression,
            ..McapOptions::default()
        };
        let topics = read_back(&to_bytes(&log, &options));
        // Rows 0, 10, ..., 990 and the last row, 999.
        assert_eq!(topics[topics::TF].len(), 101, "{compression:?}");
        assert_eq!(topics[topics::STATE].len(), 101);
    }
}

#[test]
fn output_does_not_depend_on_the_thread_count() {
    let log = helix_log(3000);
    let options = McapOptions::default();
    let mut serial = Cursor::new(Vec::new());
    write_with_workers(&mut serial, &log, &options, 1).unwrap();
    let mut parallel = Cursor::new(Vec::new());
    write_with_workers(&mut parallel, &log, &options, 3).unwrap();
    assert!(serial.into_inner() == parallel.into_inner());
}

#[test]
fn empty_log_is_a_valid_file() {
    let empty = Log::with_capacity(Layout::new(&TELEMETRY), 0);
    let topics = read_back(&to_bytes(&empty, &McapOptions::default()));
    assert!(topics.is_empty());
}

#[test]
fn decimation_keeps_first_and_last_within_the_limit() {
    for n in [0, 1, 2, 5, 1999, 2000, 2001, 4000, 10_001] {
        let items: Vec<usize> = (0..n).collect();
        let kept = decimate(&items, 2000);
        assert!(kept.len() <= 2000, "{n}");
        assert_eq!(kept.first(), items.first());
        assert_eq!(kept.last(), items.last());
    }
    assert_eq!(path_update_rows(1, 20), [0]);
    assert_eq!(path_update_rows(5, 2), [2, 4]);
    assert_eq!(*path_update_rows(10_000, 20).last().unwrap(), 9_999);
}

#[test]
fn write_to_path_is_readable() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("run.mcap");
    let json = McapOptions {
        encoding: McapEncoding::Json,
        ..McapOptions::default()
    };
    write_with(&path, &helix_log(50), &json).unwrap();
    let topics = read_back(&std::fs::read(&path).unwrap());
    assert_eq!(topics[topics::STATE].len(), 50);
    // The default is the SDK's protobuf, the bytes of `write_protobuf_to`.
    write(&path, &helix_log(50)).unwrap();
    let bytes = std::fs::read(&path).unwrap();
    assert_eq!(bytes, to_protobuf(&helix_log(50), &McapOptions::default()));
}

#[test]
fn the_scene_is_the_sdks_protobuf_and_decodes_with_the_sdk() {
    use foxglove::messages::SceneUpdate;
    use foxglove::{Decode, Encode};
    let geometry = scene::Geometry {
        arm_length: 0.23,
        rotor_speed_max: 400.0,
        thrust_max: 20.0,
    };
    let log = helix_log(2000); // 2 s at 1 kHz
    let options = McapOptions {
        vehicle: Some(geometry),
        ..McapOptions::default()
    };
    let bytes = to_bytes(&log, &options);
    let published = SceneUpdate::get_schema().unwrap();
    let mut times = Vec::new();
    for message in ::mcap::MessageStream::new(&bytes).unwrap() {
        let message = message.unwrap();
        if message.channel.topic != topics::SCENE {
            continue;
        }
        assert_eq!(message.channel.message_encoding, "protobuf");
        let schema = message.channel.schema.as_ref().unwrap();
        assert_eq!(schema.name, "foxglove.SceneUpdate");
        assert_eq!(schema.encoding, "protobuf");
        assert_eq!(
            &schema.data[..],
            &published.data[..],
            "the SDK's FileDescriptorSet"
        );
        let update = SceneUpdate::decode(&message.data[..]).unwrap();
        let row = log
            .rows()
            .find(|r| (r[T] * 1e9).round() as u64 == message.log_time)
            .unwrap();
        let ns = message.log_time;
        assert_eq!(update, scene::scene(ns, row, &geometry));
        times.push(message.log_time);
    }
    // 20 a second over 2 s (slots 0..39), and the last row's.
    assert_eq!(times.len(), 41, "{times:?}");
    assert_eq!(*times.last().unwrap(), 1_999_000_000);
    // No scene without a vehicle.
    let plain = to_bytes(&log, &McapOptions::default());
    assert!(
        ::mcap::MessageStream::new(&plain)
            .unwrap()
            .all(|m| m.unwrap().channel.topic != topics::SCENE)
    );
}

/// Messages per topic of a protobuf file: (log time, schema name, data).
fn read_protobuf(bytes: &[u8]) -> HashMap<String, Vec<(u64, String, Vec<u8>)>> {
    let mut topics: HashMap<String, Vec<(u64, String, Vec<u8>)>> = HashMap::new();
    for message in ::mcap::MessageStream::new(bytes).unwrap() {
        let message = message.unwrap();
        assert_eq!(message.channel.message_encoding, "protobuf");
        let schema = message.channel.schema.as_ref().unwrap();
        assert_eq!(schema.encoding, "protobuf");
        assert_eq!(message.publish_time, message.log_time);
        topics
            .entry(message.channel.topic.clone())
            .or_default()
            .push((message.log_time, schema.name.clone(), message.data.to_vec()));
    }
    topics
}

#[test]
fn the_protobuf_file_holds_the_json_files_messages_in_the_sdks_types() {
    use foxglove::Decode;
    use foxglove::messages::{FrameTransform, PoseInFrame, PosesInFrame};
    let geometry = scene::Geometry {
        arm_length: 0.23,
        rotor_speed_max: 400.0,
        thrust_max: 20.0,
    };
    let log = helix_log(3000);
    let options = McapOptions {
        decimation: 3,
        vehicle: Some(geometry),
        ..McapOptions::default()
    };
    let json = read_back(&to_bytes(
        &log,
        &McapOptions {
            vehicle: None,
            ..options.clone()
        },
    ));
    let proto = read_protobuf(&to_protobuf(&log, &options));
    // The scene: the JSON file's (the SDK's protobuf there too), byte for byte.
    let scenes: Vec<(u64, Vec<u8>)> = ::mcap::MessageStream::new(&to_bytes(&log, &options))
        .unwrap()
        .map(|m| m.unwrap())
        .filter(|m| m.channel.topic == topics::SCENE)
        .map(|m| (m.log_time, m.data.to_vec()))
        .collect();
    let got: Vec<(u64, Vec<u8>)> = proto[topics::SCENE]
        .iter()
        .map(|(t, _, d)| (*t, d.clone()))
        .collect();
    assert!(scenes.len() > 50 && got == scenes, "{}", scenes.len());
    let mut names: Vec<&String> = proto.keys().collect();
    names.sort();
    let mut want: Vec<&String> = json.keys().collect();
    want.push(proto.keys().find(|k| *k == topics::SCENE).unwrap());
    want.sort();
    assert_eq!(names, want);
    for (topic, messages) in &json {
        let times: Vec<u64> = messages.iter().map(|m| m.0).collect();
        let got: Vec<u64> = proto[topic].iter().map(|m| m.0).collect();
        assert_eq!(got, times, "{topic}");
    }
    let num = |v: &serde_json::Value| v.as_f64().unwrap();
    for ((_, json), (_, schema, data)) in json[topics::TF].iter().zip(&proto[topics::TF]) {
        assert_eq!(schema, "foxglove.FrameTransform");
        let tf = FrameTransform::decode(&data[..]).unwrap();
        assert_eq!(tf.parent_frame_id, frames::WORLD);
        assert_eq!(tf.child_frame_id, frames::BASE_LINK);
        let t = tf.translation.unwrap();
        let r = tf.rotation.unwrap();
        assert_eq!(
            [t.x, t.y, t.z, r.x, r.y, r.z, r.w],
            [
                num(&json["translation"]["x"]),
                num(&json["translation"]["y"]),
                num(&json["translation"]["z"]),
                num(&json["rotation"]["x"]),
                num(&json["rotation"]["y"]),
                num(&json["rotation"]["z"]),
                num(&json["rotation"]["w"]),
            ]
        );
        let stamp = tf.timestamp.unwrap();
        assert_eq!(
            (u64::from(stamp.sec()), u64::from(stamp.nsec())),
            (
                json["timestamp"]["sec"].as_u64().unwrap(),
                json["timestamp"]["nsec"].as_u64().unwrap()
            )
        );
    }
    for ((_, json), (_, _, data)) in json[topics::REFERENCE_POSE]
        .iter()
        .zip(&proto[topics::REFERENCE_POSE])
    {
        let pose = PoseInFrame::decode(&data[..]).unwrap().pose.unwrap();
        assert_eq!(
            pose.position.unwrap().z,
            num(&json["pose"]["position"]["z"])
        );
        assert_eq!(
            pose.orientation.unwrap().w,
            num(&json["pose"]["orientation"]["w"])
        );
    }
    for topic in [topics::PATH, topics::REFERENCE_PATH] {
        for ((_, json), (_, _, data)) in json[topic].iter().zip(&proto[topic]) {
            let poses = PosesInFrame::decode(&data[..]).unwrap().poses;
            let want = json["poses"].as_array().unwrap();
            assert_eq!(poses.len(), want.len(), "{topic}");
            for (p, w) in poses.iter().zip(want) {
                assert_eq!(p.position.unwrap().x, num(&w["position"]["x"]));
                assert_eq!(p.orientation.unwrap().z, num(&w["orientation"]["z"]));
            }
        }
    }
    // The state: every channel, bit for bit, against the JSON file's.
    let layout = *log.layout();
    let names = layout.names();
    for ((_, json), (_, schema, data)) in json[topics::STATE].iter().zip(&proto[topics::STATE]) {
        assert_eq!(schema, STATE_SCHEMA_NAME);
        let mut values = vec![0.0f64; names.len()];
        let mut data = &data[..];
        while !data.is_empty() {
            let tag = prost::encoding::decode_varint(&mut data).unwrap();
            let (v, rest) = data.split_at(8);
            values[(tag >> 3) as usize - 1] = f64::from_le_bytes(v.try_into().unwrap());
            data = rest;
        }
        for (name, v) in names.iter().zip(&values) {
            assert_eq!(v.to_bits(), num(&json[*name]).to_bits(), "{name}");
        }
    }
}

#[test]
fn the_protobuf_file_is_the_same_bytes_for_the_same_log() {
    let log = helix_log(2000);
    let options = McapOptions {
        vehicle: Some(scene::Geometry {
            arm_length: 0.23,
            rotor_speed_max: 400.0,
            thrust_max: 20.0,
        }),
        ..McapOptions::default()
    };
    let first = to_protobuf(&log, &options);
    std::thread::sleep(std::time::Duration::from_millis(20));
    assert!(first == to_protobuf(&log, &options));
    // No wall-clock time anywhere: every message's time is a row's.
    let times: std::collections::HashSet<u64> = log.rows().map(|r| time_ns(r[T])).collect();
    for message in ::mcap::MessageStream::new(&first).unwrap() {
        assert!(times.contains(&message.unwrap().log_time));
    }
    let summary = ::mcap::Summary::read(&first).unwrap().unwrap();
    let stats = summary.stats.unwrap();
    assert_eq!(stats.message_start_time, 0);
    assert_eq!(stats.message_end_time, 1_999_000_000);
}

#[test]
fn an_io_error_mid_file_is_an_error_not_a_short_file() {
    /// Fails every write after the first `budget` bytes.
    struct Full {
        inner: Cursor<Vec<u8>>,
        budget: usize,
    }
    impl std::io::Write for Full {
        fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
            if self.inner.get_ref().len() + buf.len() > self.budget {
                return Err(std::io::Error::other("disk full"));
            }
            self.inner.write(buf)
        }
        fn flush(&mut self) -> std::io::Result<()> {
            Ok(())
        }
    }
    impl std::io::Seek for Full {
        fn seek(&mut self, pos: std::io::SeekFrom) -> std::io::Result<u64> {
            self.inner.seek(pos)
        }
    }
    let out = Full {
        inner: Cursor::new(Vec::new()),
        budget: 100_000,
    };
    let e = write_protobuf_to(out, &helix_log(3000), &McapOptions::default())
        .err()
        .expect("the write failed");
    assert!(e.to_string().contains("disk full"), "{e}");
}
