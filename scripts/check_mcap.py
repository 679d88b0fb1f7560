#!/usr/bin/env python3
"""Check an MCAP file written by quad-sim (`quad_output::mcap`).

Usage: check_mcap.py FILE.mcap [--allow-null] [--schemas DIR] [--quiet]

Reads FILE with the PyPI `mcap` reader and checks that:

- the file is of one encoding (`output.mcap_encoding`): every channel
  protobuf under protobuf schemas (FileDescriptorSets: Foxglove's SDK's
  for the foxglove.* types, quadsim's for quadsim.State), or every channel
  JSON under JSON schemas but the vehicle's scene /quadsim/vehicle, which
  is protobuf in both; every protobuf message is decoded here with
  `protobuf`, and a foxglove.* one validated as its JSON twin against the
  published JSON schema; the topics /tf, /reference/pose, /path,
  /reference/path and /quadsim/state are all there with at least one
  message (and /quadsim/vehicle with --scene);
- every foxglove.* JSON schema in the file is byte for byte the published
  one kept in DIR (default: crates/quad-output/src/mcap/schemas/ of this
  repo, copied from the npm package @foxglove/schemas), and every message
  of a foxglove.* schema validates against it (`jsonschema`);
- foxglove messages have timestamp == log_time, frame ids world /
  base_link, unit quaternions;
- every /quadsim/state message validates against the file's quadsim.State
  schema, has exactly its fields, and every field is a JSON number (not a
  bool; `null`, written for a non-finite value, fails unless --allow-null);
  in protobuf, every field of the schema is a double and a non-finite
  value fails unless --allow-null;
- log times never decrease within a topic.

Needs: pip install mcap jsonschema protobuf (and zstandard for zstd-compressed files;
lz4 comes with mcap). Exits 0 when every check passes, 1 when one fails, 2
on bad usage or an unreadable file.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from collections import Counter
from pathlib import Path

from jsonschema import Draft202012Validator
from mcap.reader import make_reader

EXPECTED_TOPICS = ["/tf", "/reference/pose", "/path", "/reference/path", "/quadsim/state"]
SCENE_TOPIC = "/quadsim/vehicle"
# The protobuf channels a file may have: topic -> schema name.
PROTOBUF_TOPICS = {SCENE_TOPIC: "foxglove.SceneUpdate"}
DEFAULT_SCHEMAS = Path(__file__).resolve().parent.parent / "crates/quad-output/src/mcap/schemas"
MAX_REPORTED = 20


def is_number(v: object) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def stamp_ns(message: dict) -> int:
    t = message["timestamp"]
    return t["sec"] * 1_000_000_000 + t["nsec"]


def protobuf_decoder(schema):
    """The decoder of a protobuf schema (a FileDescriptorSet) of the file."""
    from google.protobuf import descriptor_pb2, descriptor_pool, message_factory

    files = descriptor_pb2.FileDescriptorSet.FromString(schema.data)
    pool = descriptor_pool.DescriptorPool()
    for f in files.file:
        pool.Add(f)
    cls = message_factory.GetMessageClass(pool.FindMessageTypeByName(schema.name))
    return cls.FromString


def proto_to_json(message) -> dict:
    """A decoded protobuf message as the JSON of Foxglove's JSON schemas:
    every field (defaults too), times as {sec, nsec}, enums as numbers."""
    from google.protobuf.descriptor import FieldDescriptor

    def value(field, v):
        if field.type == FieldDescriptor.TYPE_MESSAGE:
            if field.message_type.full_name in ("google.protobuf.Timestamp", "google.protobuf.Duration"):
                return {"sec": v.seconds, "nsec": v.nanos}
            return proto_to_json(v)
        return v

    out = {}
    for field in message.DESCRIPTOR.fields:
        v = getattr(message, field.name)
        # NOTE: protobuf 6 (upb) has `is_repeated`; older ones `label`.
        repeated = field.is_repeated if hasattr(field, "is_repeated") else field.label == FieldDescriptor.LABEL_REPEATED
        if repeated:
            out[field.name] = [value(field, x) for x in v]
        else:
            out[field.name] = value(field, v)
    return out


def check_quaternion(q: dict) -> str | None:
    norm = math.sqrt(sum(q[k] ** 2 for k in "xyzw"))
    return None if abs(norm - 1.0) < 1e-9 else f"quaternion norm {norm!r}, not 1"


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("file", type=Path)
    parser.add_argument("--allow-null", action="store_true",
                        help="accept null (non-finite) values in /quadsim/state")
    parser.add_argument("--schemas", type=Path, default=DEFAULT_SCHEMAS,
                        help="folder of the published foxglove.*.json schemas")
    parser.add_argument("--quiet", action="store_true", help="print failures only")
    parser.add_argument("--scene", action="store_true", help=f"require the vehicle's scene {SCENE_TOPIC}")
    args = parser.parse_args()

    failures: list[str] = []

    def fail(text: str) -> None:
        failures.append(text)

    validators: dict[int, Draft202012Validator] = {}
    decoders: dict[int, object] = {}
    counts: Counter[str] = Counter()
    last_time: dict[str, int] = {}
    state_fields: set[str] | None = None
    nulls = 0
    # The encoding of the channels other than the scene: one per file.
    encodings: set[str] = set()
    try:
        with args.file.open("rb") as f:
            for schema, channel, message in make_reader(f).iter_messages(log_time_order=False):
                topic = channel.topic
                counts[topic] += 1
                where = f"{topic} message {counts[topic] - 1} (log_time {message.log_time})"
                protobuf = channel.message_encoding == "protobuf"
                if topic not in PROTOBUF_TOPICS:
                    encodings.add(channel.message_encoding)
                if protobuf or topic in PROTOBUF_TOPICS:
                    if channel.message_encoding != "protobuf" or schema is None or schema.encoding != "protobuf":
                        fail(f"{topic}: message encoding {channel.message_encoding!r}, not 'protobuf' under a protobuf schema")
                        continue
                    if topic in PROTOBUF_TOPICS and schema.name != PROTOBUF_TOPICS[topic]:
                        fail(f"{topic}: schema {schema.name!r}, not {PROTOBUF_TOPICS[topic]!r}")
                        continue
                elif channel.message_encoding != "json":
                    fail(f"{topic}: message encoding {channel.message_encoding!r}, not 'json'")
                    continue
                elif schema is None or schema.encoding != "jsonschema":
                    fail(f"{topic}: schema encoding is not 'jsonschema'")
                    continue
                if protobuf and schema.id not in decoders:
                    decoders[schema.id] = protobuf_decoder(schema)
                    if schema.name == "quadsim.State":
                        from google.protobuf.descriptor import FieldDescriptor

                        fields = decoders[schema.id](b"").DESCRIPTOR.fields
                        state_fields = {f.name for f in fields}
                        for f in fields:
                            if f.type != FieldDescriptor.TYPE_DOUBLE:
                                fail(f"quadsim.State: field {f.name!r} is not a double")
                        validators[schema.id] = None
                    else:
                        published = args.schemas / f"{schema.name}.json"
                        if not published.is_file():
                            fail(f"{schema.name}: no published schema {published}")
                            continue
                        published_json = json.loads(published.read_bytes())
                        validators[schema.id] = Draft202012Validator(published_json)
                if schema.id not in validators:
                    schema_json = json.loads(schema.data)
                    Draft202012Validator.check_schema(schema_json)
                    validators[schema.id] = Draft202012Validator(schema_json)
                    if schema.name.startswith("foxglove."):
                        published = args.schemas / f"{schema.name}.json"
                        if not published.is_file():
                            fail(f"{schema.name}: no published schema {published}")
                        elif published.read_bytes() != schema.data:
                            fail(f"{schema.name}: schema in the file differs from {published}")
                    if schema.name == "quadsim.State":
                        state_fields = set(schema_json["properties"])
                if last_time.get(topic, 0) > message.log_time:
                    fail(f"{where}: log time goes back from {last_time[topic]}")
                last_time[topic] = message.log_time

                data = proto_to_json(decoders[schema.id](message.data)) if protobuf else json.loads(message.data)
                if topic == "/quadsim/state":
                    for key, value in data.items():
                        if value is None or (protobuf and is_number(value) and not math.isfinite(value)):
                            nulls += 1
                            if not args.allow_null:
                                fail(f"{where}: field {key!r} is null (a non-finite value)")
                        elif not is_number(value):
                            fail(f"{where}: field {key!r} = {value!r} is not a number")
                    if state_fields is not None and set(data) != state_fields:
                        fail(f"{where}: fields differ from the schema: {sorted(set(data) ^ state_fields)}")
                    # nulls are reported above (or allowed); validate the rest
                    data = {k: (0.0 if v is None else v) for k, v in data.items()}
                if validators[schema.id] is not None:
                    for error in validators[schema.id].iter_errors(data):
                        fail(f"{where}: {schema.name}: {error.message} at {list(error.absolute_path)}")

                if schema.name == "foxglove.SceneUpdate":
                    for entity in data["entities"]:
                        if stamp_ns(entity) != message.log_time:
                            fail(f"{where}: entity {entity['id']} timestamp {stamp_ns(entity)} ns != log_time")
                        if entity["frame_id"] not in ("world", "base_link"):
                            fail(f"{where}: entity {entity['id']} in frame {entity['frame_id']!r}")
                elif schema.name.startswith("foxglove."):
                    try:
                        if stamp_ns(data) != message.log_time:
                            fail(f"{where}: timestamp {stamp_ns(data)} ns != log_time")
                        if schema.name == "foxglove.FrameTransform":
                            if (data["parent_frame_id"], data["child_frame_id"]) != ("world", "base_link"):
                                fail(f"{where}: frames {data['parent_frame_id']} -> {data['child_frame_id']}")
                            problem = check_quaternion(data["rotation"])
                            if problem:
                                fail(f"{where}: {problem}")
                        else:
                            if data["frame_id"] != "world":
                                fail(f"{where}: frame_id {data['frame_id']!r}, not 'world'")
                            poses = [data["pose"]] if "pose" in data else data["poses"]
                            for pose in poses:
                                problem = check_quaternion(pose["orientation"])
                                if problem:
                                    fail(f"{where}: {problem}")
                                    break
                    except (KeyError, TypeError):
                        pass  # already reported by the schema validation
    except Exception as e:  # noqa: BLE001 - any reader error means an unreadable file
        print(f"check_mcap: cannot read {args.file}: {type(e).__name__}: {e}", file=sys.stderr)
        return 2

    if len(encodings) > 1:
        fail(f"the file mixes the encodings {sorted(encodings)} (the scene aside)")
    for topic in EXPECTED_TOPICS + ([SCENE_TOPIC] if args.scene else []):
        if counts[topic] == 0:
            fail(f"topic {topic} is missing or empty")

    if not args.quiet:
        for topic, n in sorted(counts.items()):
            print(f"{topic}: {n} messages")
        if nulls:
            print(f"/quadsim/state: {nulls} null values")
    if failures:
        for text in failures[:MAX_REPORTED]:
            print(f"FAIL {text}", file=sys.stderr)
        if len(failures) > MAX_REPORTED:
            print(f"... and {len(failures) - MAX_REPORTED} more failures", file=sys.stderr)
        return 1
    if not args.quiet:
        print(f"{args.file}: OK")
    return 0


if __name__ == "__main__":
    sys.exit(main())
