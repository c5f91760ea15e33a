"""Validates every message of an rwsim recording against its channel's JSON schema with the
PyPI `jsonschema` package, reading the file with the PyPI `mcap` reader (both independent of
rwsim). Prints JSON: per topic the schema name and the number of messages validated, the
foxglove.Log levels seen, and the first errors; a field that the schema does not declare is an
error too (Foxglove lists only declared fields). Used by tests/python_reader.rs."""
import json
import sys

import jsonschema
from mcap.reader import make_reader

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
with open(sys.argv[1], "rb") as f:
    for schema, channel, message in make_reader(f).iter_messages():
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
        t = out["topics"].setdefault(channel.topic, {"schema": schema.name, "messages": 0})
        t["messages"] += 1
        if schema.name == "foxglove.Log" and data["level"] not in out["log_levels"]:
            out["log_levels"].append(data["level"])
print(json.dumps(out))
