"""Reads an rwsim recording with the PyPI `mcap` package (an independent reader) and prints
JSON: message counts per topic, event times and kinds, the summary, and the scenario
attachment's name. Used by tests/it/python_reader.rs; CI installs the package (see .ci/run)."""
import json
import sys

from mcap.reader import make_reader

with open(sys.argv[1], "rb") as f:
    reader = make_reader(f)
    counts = {}
    events = []
    summary = None
    for schema, channel, message in reader.iter_messages():
        counts[channel.topic] = counts.get(channel.topic, 0) + 1
        if schema.encoding not in ("jsonschema", "protobuf"):
            raise SystemExit(f"{channel.topic}: schema encoding {schema.encoding}")
        if schema.encoding == "protobuf":
            continue
        data = json.loads(message.data)
        if channel.topic == "/events":
            events.append({"t_s": data["t_s"], "kind": data["kind"], "log_time": message.log_time})
        if channel.topic == "/summary":
            summary = data
    attachments = [a.name for a in reader.iter_attachments()]
    metadata = {m.name: dict(m.metadata) for m in reader.iter_metadata()}
print(json.dumps({"counts": counts, "events": events, "summary": summary,
                  "attachments": attachments, "metadata": metadata}))
