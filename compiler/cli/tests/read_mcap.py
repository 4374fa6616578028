"""Reads a `sotc run --log mcap` file with the independent `mcap` reader and checks it against
the `log.csv` and `schedule.json` of the same run directory.

Usage: read_mcap.py RUN_DIR [--cut] [--foxglove-schemas DIR]. Reads RUN_DIR/log.mcap. Exits non-zero, saying why, when a
topic, schema, count, timestamp or value is not what docs/logs.md promises.

Without `--cut` the file must be whole: its chunk CRCs and data-section CRC are validated by the
`mcap` package, the summary's CRC here (zlib), and the summary's statistics must count the
messages read. With `--cut` the file is one whose writing stopped: it has no summary, and every
message up to the torn end must read and agree with the CSV.

With `--foxglove-schemas DIR` (the JSON schemas Foxglove publishes, one `foxglove.NAME.json`
each, as `foxglove/export.js` writes them from the `@foxglove/schemas` package), every message
on a channel with a `foxglove.*` schema must validate against Foxglove's own schema of that name
(with `jsonschema`), so that Foxglove reads it as the type it names.
"""

import csv
import json
import math
import os
import struct
import sys
import zlib

from mcap.exceptions import EndOfFile
from mcap.reader import make_reader
from mcap.records import Footer, Message, Schema, Channel
from mcap.stream_reader import StreamReader

# Topic -> schema name, as documented in docs/logs.md (contacts: `/contacts/NAME`).
SCHEMAS = {
    "/joint_states": "foxglove.JointStates",
    "/base_pose": "foxglove.PoseInFrame",
    "/tf": "foxglove.FrameTransform",
    "/com": "foxglove.Point3",
    "/zmp": "foxglove.Point3",
    "/task_errors": "sot.TaskErrors",
    "/solver": "sot.Timing",
    "/events": "foxglove.Log",
}
CONTACT_SCHEMA = "sot.ContactWrench"
# Topics with one message per cycle.
EVERY_CYCLE = ["/joint_states", "/base_pose", "/tf", "/com", "/task_errors", "/solver"]
# Both files print the same binary64 values (shortest round trip in JSON, exact in the CSV),
# so values agree to rounding; the contact force is a sum of up to 8 points' forces, in N.
TOLERANCE = 1e-9
FORCE_TOLERANCE = 1e-6
# The `foxglove.Log` levels of the events.
LEVELS = {"phase": 2, "diagnostic": 3, "fall": 4}


def fail(message):
    print(f"error: {message}")
    sys.exit(1)


def close(a, b, tolerance=TOLERANCE):
    if a is None or b is None:
        return a is None and b is None
    return abs(a - b) <= tolerance * max(1.0, abs(a), abs(b))


def number(text):
    if text == "":
        return None  # an empty field: no value this cycle
    value = float(text)
    return value if math.isfinite(value) else None


def read_csv(path):
    with open(path, newline="") as stream:
        rows = list(csv.reader(stream))
    header = rows[0]
    columns = {name: k for k, name in enumerate(header)}
    table = {}
    for row in rows[1:]:
        if len(row) != len(header):
            continue  # a torn last row
        values = [number(x) for x in row]
        table[round(values[0] * 1e9)] = values
    return header, columns, table


def read_whole(path):
    """The messages through the seeking reader, with every CRC checked; the summary."""
    with open(path, "rb") as stream:
        reader = make_reader(stream, validate_crcs=True)
        summary = reader.get_summary()
        if summary is None:
            fail("the file has no summary section")
        messages = [(s, c, m) for s, c, m in reader.iter_messages(log_time_order=False)]
    # The whole file linearly, with the data section's CRC checked.
    with open(path, "rb") as stream:
        records = list(StreamReader(stream, validate_crcs=True).records)
    if not isinstance(records[-1], Footer):
        fail("the file does not end with a footer")
    if sum(isinstance(r, Message) for r in records) != len(messages):
        fail("the linear and the indexed readings disagree")
    # The summary CRC: the summary section and the footer up to its CRC field.
    with open(path, "rb") as stream:
        data = stream.read()
    footer_start = len(data) - 8 - 29
    summary_start, _offsets, crc = struct.unpack_from("<QQI", data, footer_start + 9)
    if zlib.crc32(data[summary_start : len(data) - 8 - 4]) != crc:
        fail("the summary's CRC is wrong")
    return summary, messages


def read_cut(path):
    """The messages of a file whose writing stopped, up to its torn end."""
    schemas, channels, messages = {}, {}, []
    with open(path, "rb") as stream:
        try:
            for record in StreamReader(stream, validate_crcs=True).records:
                if isinstance(record, Schema):
                    schemas[record.id] = record
                elif isinstance(record, Channel):
                    channels[record.id] = record
                elif isinstance(record, Message):
                    channel = channels[record.channel_id]
                    messages.append((schemas[channel.schema_id], channel, record))
                elif isinstance(record, Footer):
                    fail("the cut file has a footer")
        except EndOfFile:
            pass
    return messages


def foxglove_validators(directory):
    """A validator per Foxglove schema name, from Foxglove's published JSON schemas."""
    from jsonschema import Draft7Validator

    validators = {}
    for name in os.listdir(directory):
        if name.startswith("foxglove.") and name.endswith(".json"):
            with open(os.path.join(directory, name)) as stream:
                schema = json.load(stream)
            Draft7Validator.check_schema(schema)
            validators[name[: -len(".json")]] = Draft7Validator(schema)
    if not validators:
        fail(f"no Foxglove schema in {directory}")
    return validators


def main():
    run_dir = sys.argv[1]
    cut = "--cut" in sys.argv[2:]
    foxglove = None
    if "--foxglove-schemas" in sys.argv[2:]:
        foxglove = foxglove_validators(sys.argv[sys.argv.index("--foxglove-schemas") + 1])
    checked = {}
    header, columns, table = read_csv(os.path.join(run_dir, "log.csv"))
    with open(os.path.join(run_dir, "schedule.json")) as stream:
        schedule = json.load(stream)
    times = sorted(table)
    path = os.path.join(run_dir, "log.mcap")
    if cut:
        summary, messages = None, read_cut(path)
    else:
        summary, messages = read_whole(path)
    if not messages:
        fail("no message reads")

    period_ns = round(schedule["control_period"] * 1e9)
    by_topic = {}
    for schema, channel, message in messages:
        topic = channel.topic
        expected = CONTACT_SCHEMA if topic.startswith("/contacts/") else SCHEMAS.get(topic)
        if expected is None:
            fail(f"unexpected topic {topic}")
        if schema.name != expected or schema.encoding != "jsonschema":
            fail(f"{topic} has schema {schema.name} ({schema.encoding})")
        json.loads(schema.data)
        if channel.message_encoding != "json":
            fail(f"{topic} is encoded as {channel.message_encoding}")
        if message.publish_time != message.log_time:
            fail(f"{topic}: publish time differs from log time")
        if topic != "/events" and message.log_time % period_ns != 0:
            fail(f"{topic}: time {message.log_time} ns is not on the control period's grid")
        data = json.loads(message.data)
        if foxglove is not None and schema.name.startswith("foxglove."):
            validator = foxglove.get(schema.name)
            if validator is None:
                fail(f"{topic}: Foxglove publishes no schema {schema.name}")
            error = next(iter(validator.iter_errors(data)), None)
            if error is not None:
                fail(f"{topic}: a message is not a {schema.name} by Foxglove's schema: {error.message} at {list(error.absolute_path)}")
            checked[schema.name] = checked.get(schema.name, 0) + 1
        by_topic.setdefault(topic, []).append((message.log_time, message.sequence, data))
    for topic, items in by_topic.items():
        for k, (time, sequence, data) in enumerate(items):
            if sequence != k:
                fail(f"{topic}: message {k} has sequence {sequence}")
            if k > 0 and time < items[k - 1][0]:
                fail(f"{topic}: time goes back at {time} ns")
            if "timestamp" in data:
                stamp = data["timestamp"]
                if stamp["sec"] * 1_000_000_000 + stamp["nsec"] != time:
                    fail(f"{topic}: timestamp {stamp} is not the log time {time} ns")

    # Counts: one message per cycle of the CSV (a prefix of it when cut).
    cycles = len(by_topic.get("/joint_states", []))
    if cut:
        if not 0 < cycles < len(times):
            fail(f"the cut file has {cycles} cycles of {len(times)}")
    for topic in EVERY_CYCLE:
        stamps = [time for time, _, _ in by_topic.get(topic, [])]
        # When cut, the last cycle may be cut between topics.
        if stamps != times[: len(stamps)] or len(stamps) < (cycles - 1 if cut else len(times)):
            fail(f"{topic} has {len(stamps)} messages, not one per cycle of log.csv ({len(times)})")

    def value(row, name):
        k = columns.get(name)
        return None if k is None else row[k]

    # Values against the CSV.
    q_names = [name for name in header if name.startswith("q:")]
    for time, _, data in by_topic["/joint_states"]:
        row = table[time]
        if len(data["joints"]) == 0:
            fail("/joint_states has no joint")
        for state in data["joints"]:
            joint = state["name"]
            for key, prefix in (("position", "q:"), ("velocity", "v:"), ("effort", "tau:")):
                # A field without a value (an unactuated joint's effort) is left out.
                if not close(state.get(key), value(row, prefix + joint)):
                    fail(f"/joint_states {key} of {joint} at {time} ns: {state.get(key)} against the CSV's {value(row, prefix + joint)}")
    base = q_names[:7]
    for time, _, data in by_topic.get("/base_pose", []):
        row = table[time]
        pose = data["pose"]
        got = [pose["position"][a] for a in "xyz"] + [pose["orientation"][a] for a in "xyzw"]
        if not all(close(g, row[columns[c]]) for g, c in zip(got, base)):
            fail(f"/base_pose at {time} ns: {got} against the CSV's {base}")
    for time, _, data in by_topic.get("/tf", []):
        row = table[time]
        got = [data["translation"][a] for a in "xyz"] + [data["rotation"][a] for a in "xyzw"]
        if not all(close(g, row[columns[c]]) for g, c in zip(got, base)):
            fail(f"/tf at {time} ns disagrees with the CSV")
    for time, _, data in by_topic.get("/com", []):
        row = table[time]
        if not all(close(data[a], value(row, "com:" + a)) for a in "xyz"):
            fail(f"/com at {time} ns disagrees with the CSV")
    zmp_rows = [t for t in times if value(table[t], "zmp:x") is not None]
    zmp = by_topic.get("/zmp", [])
    if [t for t, _, _ in zmp] != zmp_rows[: len(zmp)] or (not cut and len(zmp) != len(zmp_rows)):
        fail("/zmp is not in every cycle with a ZMP in the CSV")
    for time, _, data in zmp:
        row = table[time]
        if not (close(data["x"], value(row, "zmp:x")) and close(data["y"], value(row, "zmp:y"))):
            fail(f"/zmp at {time} ns disagrees with the CSV")
    tasks = [name[len("error:"):] for name in header if name.startswith("error:")]
    for time, _, data in by_topic["/task_errors"]:
        row = table[time]
        expected = {task: value(row, "error:" + task) for task in tasks}
        expected = {task: e for task, e in expected.items() if e is not None}
        got = {k: v for k, v in data.items() if k != "timestamp"}
        if got.keys() != expected.keys() or not all(close(got[k], expected[k]) for k in got):
            fail(f"/task_errors at {time} ns: {got} against the CSV's {expected}")
    for time, _, data in by_topic["/solver"]:
        row = table[time]
        if not (close(data["solve_us"], value(row, "solve_us")) and close(data["cycle_us"], value(row, "cycle_us"))):
            fail(f"/solver at {time} ns disagrees with the CSV")

    # Contacts: the wrenches of a cycle sum to the CSV's contact-point forces.
    force_columns = [[columns[f"f:{k}:{a}"] for a in "xyz"] for k in range(len(header)) if f"f:{k}:x" in columns]
    total = {}
    for topic, items in by_topic.items():
        if not topic.startswith("/contacts/"):
            continue
        name = topic[len("/contacts/"):]
        for time, _, data in items:
            if data["contact"] != name or data["frame_id"] != "world":
                fail(f"{topic} names {data['contact']} in {data['frame_id']}")
            if not all(math.isfinite(data[key][a]) for key in ("point", "torque") for a in "xyz"):
                fail(f"{topic} at {time} ns has a non-finite point or torque")
            sums = total.setdefault(time, [0.0, 0.0, 0.0])
            for k, a in enumerate("xyz"):
                sums[k] += data["force"][a]
    for time, sums in total.items():
        row = table[time]
        expected = [sum(row[c[k]] for c in force_columns if row[c[k]] is not None) for k in range(3)]
        if not all(close(s, e, FORCE_TOLERANCE) for s, e in zip(sums, expected)):
            fail(f"the contact wrenches at {time} ns sum to {sums}, the CSV's forces to {expected}")
    if not cut and sorted(total) != times:
        fail("a cycle has no contact wrench")
    weight = total[times[0]][2]
    if not 100.0 < weight < 5000.0:
        fail(f"the feet do not carry the robot at the start: {weight} N")

    # Events: each phase that starts within the run, in order, at its start.
    half = period_ns // 2
    phases = [(round(p["start"] * 1e9), p) for p in schedule["phases"] if round(p["start"] * 1e9) <= times[-1] + half]
    events = by_topic.get("/events", [])
    phase_events = [(t, d) for t, _, d in events if d["name"] == "phase"]
    for time, _, data in events:
        if data["level"] != LEVELS.get(data["name"]):
            fail(f"/events: {data['name']} at level {data['level']}")
    if not cut and len(phase_events) != len(phases):
        fail(f"/events has {len(phase_events)} phases, the run {len(phases)}")
    for (time, data), (start, phase) in zip(phase_events, phases):
        names = [schedule["contacts"][c]["name"] for c in phase["contacts"]] or ["flight"]
        if time != start or not all(n in data["message"] for n in names):
            fail(f"/events: `{data['message']}` at {time} ns is not the phase at {start} ns")

    if summary is not None:
        counts = summary.statistics.channel_message_counts
        for channel_id, channel in summary.channels.items():
            if counts.get(channel_id, 0) != len(by_topic.get(channel.topic, [])):
                fail(f"the summary counts {counts.get(channel_id)} messages on {channel.topic}")
        if summary.statistics.message_count != len(messages):
            fail("the summary's message count disagrees with the messages")
        if summary.statistics.chunk_count != len(summary.chunk_indexes):
            fail("the summary's chunk count disagrees with its chunk indexes")
        if summary.statistics.message_end_time != times[-1]:
            fail(f"the summary's end time is {summary.statistics.message_end_time} ns")
    if foxglove is not None:
        used = {s for s in SCHEMAS.values() if s.startswith("foxglove.")}
        missing = used - set(checked)
        if missing and not cut:
            fail(f"no message checked against Foxglove's {sorted(missing)}")
        print("Foxglove's schemas: " + ", ".join(f"{n} {name}" for name, n in sorted(checked.items())))
    print(f"ok: {len(messages)} messages on {len(by_topic)} topics, {cycles} cycles")


main()
