#!/usr/bin/env python3
"""Compares two MCAP files message by message, so that a refactor of the log writers can show it
changed no message (and a deliberate change can show exactly what it changed).

  tools/mcap_diff.py BEFORE.mcap AFTER.mcap            # exit 0 when every message is the same
  tools/mcap_diff.py --fields BEFORE.mcap AFTER.mcap   # also: which fields of which topic changed

Compared: the metadata records (name and every key/value), and per topic the schema (name,
encoding, bytes), the message encoding and, message by message in the order written, the log
time, publish time, sequence number and data bytes. The chunk layout, compression and index
records are not compared (they may change without changing what a reader gets). With --fields,
JSON messages are decoded and each changed, added or removed field is counted with one example
(before -> after); protobuf messages (foxglove schemas) are decoded the same way, and the
`foxglove.Log` messages of an events topic are listed by text (- only before, + only after).

Needs the `mcap` and `mcap-protobuf-support` PyPI packages (not run in CI):
  python3 -m venv /tmp/mcap-venv && /tmp/mcap-venv/bin/pip install mcap mcap-protobuf-support zstandard lz4
  /tmp/mcap-venv/bin/python tools/mcap_diff.py before.mcap after.mcap
"""

import json
import sys
from collections import defaultdict

from mcap.reader import make_reader

try:
    from google.protobuf.json_format import MessageToDict
    from mcap_protobuf.decoder import DecoderFactory
except ImportError:  # --fields on protobuf topics needs it; the byte comparison does not
    DecoderFactory = None


def read(path):
    """(metadata {name: {key: value}}, {topic: (schema tuple, message encoding, [messages])})."""
    with open(path, "rb") as f:
        reader = make_reader(f)
        metadata = defaultdict(list)
        for m in reader.iter_metadata():
            metadata[m.name].append(dict(m.metadata))
        topics = {}
        for schema, channel, message in reader.iter_messages(log_time_order=False):
            key = (schema.name, schema.encoding, bytes(schema.data)) if schema else None
            entry = topics.setdefault(channel.topic, (key, channel.message_encoding, dict(channel.metadata), []))
            entry[3].append((message.log_time, message.publish_time, message.sequence, bytes(message.data)))
        return dict(metadata), topics


def decoded(schema, encoding, data):
    if encoding == "json":
        return json.loads(data)
    if encoding == "protobuf" and DecoderFactory is not None:
        name, schema_encoding, schema_data = schema

        class S:  # the decoder factory reads these attributes of a schema record
            pass

        s = S()
        s.id, s.name, s.encoding, s.data = 0, name, schema_encoding, schema_data
        decode = DecoderFactory().decoder_for(encoding, s)
        return MessageToDict(decode(data), preserving_proto_field_name=True)
    return None


def flat(value, prefix=""):
    """{dotted path: leaf} of a decoded message (arrays as whole leaves, shortened)."""
    if isinstance(value, dict):
        out = {}
        for k, v in value.items():
            out.update(flat(v, f"{prefix}.{k}" if prefix else k))
        return out
    return {prefix: value}


def short(v):
    text = json.dumps(v, ensure_ascii=False)
    return text if len(text) <= 90 else text[:87] + "..."


def main():
    args = [a for a in sys.argv[1:] if not a.startswith("--")]
    fields = "--fields" in sys.argv[1:]
    if len(args) != 2:
        print(__doc__.split("\n\n")[1], file=sys.stderr)
        sys.exit(2)
    (meta_a, topics_a), (meta_b, topics_b) = read(args[0]), read(args[1])
    problems = []
    if meta_a != meta_b:
        for name in sorted(set(meta_a) | set(meta_b)):
            a, b = meta_a.get(name), meta_b.get(name)
            if a != b:
                keys = sorted({k for r in (a or []) + (b or []) for k in r})
                changed = [k for k in keys if [r.get(k) for r in a or []] != [r.get(k) for r in b or []]]
                problems.append(f"metadata {name!r}: keys differ: {changed}")
    for topic in sorted(set(topics_a) | set(topics_b)):
        if topic not in topics_b:
            problems.append(f"{topic}: only in {args[0]} ({len(topics_a[topic][3])} messages)")
            continue
        if topic not in topics_a:
            problems.append(f"{topic}: only in {args[1]} ({len(topics_b[topic][3])} messages)")
            continue
        (sa, ea, ca, ma), (sb, eb, cb, mb) = topics_a[topic], topics_b[topic]
        if sa != sb:
            what = "name" if sa[0] != sb[0] else "encoding" if sa[1] != sb[1] else "bytes"
            problems.append(f"{topic}: schema {what} differs ({sa[0]} -> {sb[0]})")
        if ea != eb or ca != cb:
            problems.append(f"{topic}: channel differs (encoding {ea} -> {eb}, metadata {ca} -> {cb})")
        if len(ma) != len(mb):
            problems.append(f"{topic}: {len(ma)} -> {len(mb)} messages")
        counts = {"log time": 0, "publish time": 0, "sequence": 0, "data": 0}
        first = None
        changes = defaultdict(lambda: [0, None])
        for k, (a, b) in enumerate(zip(ma, mb)):
            for i, name in enumerate(counts):
                if a[i] != b[i]:
                    counts[name] += 1
                    first = first if first is not None else (k, name)
            if fields and a[3] != b[3]:
                da, db = decoded(sa, ea, a[3]), decoded(sb, eb, b[3])
                if da is None or db is None:
                    continue
                fa, fb = flat(da), flat(db)
                for key in sorted(set(fa) | set(fb)):
                    if fa.get(key, "<absent>") != fb.get(key, "<absent>"):
                        c = changes[key]
                        c[0] += 1
                        c[1] = c[1] or (k, fa.get(key, "<absent>"), fb.get(key, "<absent>"))
        if any(counts.values()):
            differing = ", ".join(f"{n} {c}" for n, c in counts.items() if c)
            problems.append(f"{topic}: of {min(len(ma), len(mb))} messages, these differ: {differing} (first: message {first[0]}, {first[1]})")
        if fields and sa and sa[0] == "foxglove.Log" and ma != mb:
            # Events: which messages left and which came, by their text (their count may change).
            text = lambda schema, enc, m: decoded(schema, enc, m[3]).get("message", "")
            before = [text(sa, ea, m) for m in ma]
            after = [text(sb, eb, m) for m in mb]
            gone = [t for t in before if t not in after]
            new = [t for t in after if t not in before]
            problems.append(f"    {topic}: {len(gone)} messages only before, {len(new)} only after")
            problems.extend(f"      - {t}" for t in gone)
            problems.extend(f"      + {t}" for t in new)
        else:
            for key, (n, (k, before, after)) in sorted(changes.items()):
                problems.append(f"    {topic}.{key}: {n} messages, e.g. #{k}: {short(before)} -> {short(after)}")
    total = sum(len(t[3]) for t in topics_a.values())
    if problems:
        print(f"{args[0]} -> {args[1]}: differ")
        for p in problems:
            print("  " + p)
        sys.exit(1)
    print(f"identical: {total} messages on {len(topics_a)} topics, metadata {sorted(meta_a)}")


if __name__ == "__main__":
    main()
