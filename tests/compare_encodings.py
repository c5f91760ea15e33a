"""Reads two recordings of the same run (one protobuf and one JSON, or one in zstd chunks and
one uncompressed) with the PyPI `mcap` reader, the protobuf messages decoded by
`mcap-protobuf-support` and Google's `protobuf` (all independent of rwsim), and compares every
message of the dense channels (and of /events and /log, JSON in both) field by field, each
number exactly. A protobuf message is turned into the JSON objects' form by walking its
descriptor: every declared field, repeated fields as lists, enums as numbers, and
google.protobuf.Timestamp/Duration as {"sec", "nsec"} (the form of Foxglove's JSON schemas).
Prints JSON: the messages compared per topic and the first mismatches. Used by
tests/it/python_reader.rs."""
import json
import sys

from mcap.reader import make_reader
from mcap_protobuf.decoder import DecoderFactory

DENSE = ["/state", "/contact", "/excitation", "/scene"]
# JSON in both encodings: compared too.
SPARSE = ["/events", "/log"]


def as_json(msg):
    d = msg.DESCRIPTOR
    if d.full_name in ("google.protobuf.Timestamp", "google.protobuf.Duration"):
        return {"sec": msg.seconds, "nsec": msg.nanos}
    out = {}
    for f in d.fields:
        v = getattr(msg, f.name)
        one = (lambda x: as_json(x)) if f.message_type is not None else (lambda x: x)
        out[f.name] = [one(x) for x in v] if f.is_repeated else one(v)
    return out


def read(path):
    topics = {}
    with open(path, "rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        for schema, channel, message in reader.iter_messages(topics=DENSE + SPARSE):
            if schema.encoding == "protobuf":
                decoder = DecoderFactory().decoder_for(channel.message_encoding, schema)
                data = as_json(decoder(message.data))
            else:
                data = json.loads(message.data)
            topics.setdefault(channel.topic, []).append(
                (message.log_time, schema.encoding, data))
    return topics


pb, js = read(sys.argv[1]), read(sys.argv[2])
out = {"compared": {}, "encodings": {}, "mismatches": []}
for topic in sorted(set(pb) | set(js)):
    a, b = pb.get(topic, []), js.get(topic, [])
    out["encodings"][topic] = [sorted({m[1] for m in a}), sorted({m[1] for m in b})]
    if len(a) != len(b):
        out["mismatches"].append(f"{topic}: {len(a)} messages against {len(b)}")
        continue
    for (ta, _, x), (tb, _, y) in zip(a, b):
        if ta != tb or x != y:
            if len(out["mismatches"]) < 10:
                out["mismatches"].append(f"{topic} at {ta} ns: {x} against {y} at {tb} ns")
    out["compared"][topic] = len(a)
print(json.dumps(out))
