"""Validates every message of an rwsim recording against its channel's schema, reading the
file with the PyPI `mcap` reader (independent of rwsim): a JSON message against its JSON schema
with the PyPI `jsonschema` package, a protobuf message by decoding it through its channel's
descriptor set with `mcap-protobuf-support` and Google's `protobuf`, with nothing left over
(no unknown fields). Prints JSON: per topic the schema name, its encoding and the number of
messages validated, the foxglove.Log levels seen, and the first errors; a field that the schema
does not declare is an error too (Foxglove lists only declared fields). Used by
tests/it/python_reader.rs."""
import json
import sys

import jsonschema
from google.protobuf.unknown_fields import UnknownFieldSet
from mcap.reader import make_reader
from mcap_protobuf.decoder import DecoderFactory

out = {"topics": {}, "log_levels": [], "errors": []}


def undeclared(schema, data, path):
    """Fields of `data` that `schema` (and its nested object schemas) does not declare."""
    found = []
    if isinstance(data, dict) and "properties" in schema:
        for k, v in data.items():
            if k not in schema["properties"]:
                found.append(f"{path}.{k}")
            else:
                found += undeclared(schema["properties"][k], v, f"{path}.{k}")
    elif isinstance(data, list) and isinstance(schema.get("items"), dict):
        for i, v in enumerate(data):
            found += undeclared(schema["items"], v, f"{path}[{i}]")
    return found


validators = {}
def unknown(msg, path):
    """Fields of `msg` (and the messages in it) that its descriptor does not declare."""
    found = [f"{path}: field {u.field_number}" for u in UnknownFieldSet(msg)]
    for field, value in msg.ListFields():
        if field.message_type is None:
            continue
        items = value if field.is_repeated else [value]
        for i, v in enumerate(items):
            found += unknown(v, f"{path}.{field.name}[{i}]")
    return found


class JsonDecoderFactory:
    """The `mcap` reader's decoder of `json` messages (it ships none)."""

    def decoder_for(self, message_encoding, schema):
        return json.loads if message_encoding == "json" else None


with open(sys.argv[1], "rb") as f:
    reader = make_reader(f, decoder_factories=[DecoderFactory(), JsonDecoderFactory()])
    for schema, channel, message, decoded in reader.iter_decoded_messages():
        t = out["topics"].setdefault(
            channel.topic, {"schema": schema.name, "encoding": schema.encoding, "messages": 0})
        t["messages"] += 1
        if schema.encoding == "protobuf":
            if decoded.DESCRIPTOR.full_name != schema.name:
                out["errors"].append(f"{channel.topic}: decoded as {decoded.DESCRIPTOR.full_name}")
            for u in unknown(decoded, channel.topic):
                if len(out["errors"]) < 10:
                    out["errors"].append(f"{u}: not declared in {schema.name}")
            continue
        if schema.id not in validators:
            s = json.loads(schema.data)
            cls = jsonschema.validators.validator_for(s)
            cls.check_schema(s)
            validators[schema.id] = cls(s)
        data = json.loads(message.data)
        for e in validators[schema.id].iter_errors(data):
            if len(out["errors"]) < 10:
                out["errors"].append(f"{channel.topic} at {message.log_time} ns: {e.message}")
        for u in undeclared(json.loads(schema.data), data, channel.topic):
            if len(out["errors"]) < 10:
                out["errors"].append(f"{u}: not declared in {schema.name}")
        if schema.name == "foxglove.Log" and data["level"] not in out["log_levels"]:
            out["log_levels"].append(data["level"])
print(json.dumps(out))
