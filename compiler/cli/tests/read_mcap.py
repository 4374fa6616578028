"""Reads a `sotc run --log mcap` file with the independent `mcap` reader and checks it.

Usage: read_mcap.py LOG.mcap CYCLES. Exits non-zero, saying why, when a topic, schema, count or
timestamp is not what docs/logs.md promises.
"""

import json
import sys

from mcap.reader import make_reader

# Topic -> schema name, as documented in docs/logs.md.
SCHEMAS = {
    "/joint_states": "sot.JointState",
    "/base_pose": "foxglove.PoseInFrame",
    "/tf": "foxglove.FrameTransform",
    "/com": "foxglove.Point3",
    "/zmp": "foxglove.Point3",
    "/task_errors": "sot.TaskErrors",
    "/solver": "sot.Timing",
    "/contacts/left_foot": "sot.ContactWrench",
    "/contacts/right_foot": "sot.ContactWrench",
}
# Topics with one message per cycle.
EVERY_CYCLE = ["/joint_states", "/base_pose", "/tf", "/com", "/task_errors", "/solver"]
# The control period (ns) of the yoga piece.
PERIOD_NS = 5_000_000


def fail(message):
    print(f"error: {message}")
    sys.exit(1)


def main():
    path, cycles = sys.argv[1], int(sys.argv[2])
    counts = {}
    last_time = {}
    first = {}
    with open(path, "rb") as stream:
        reader = make_reader(stream)
        summary = reader.get_summary()
        if summary is None:
            fail("the file has no summary section")
        for schema, channel, message in reader.iter_messages():
            topic = channel.topic
            if topic not in SCHEMAS:
                fail(f"unexpected topic {topic}")
            if schema.name != SCHEMAS[topic] or schema.encoding != "jsonschema":
                fail(f"{topic} has schema {schema.name} ({schema.encoding})")
            json.loads(schema.data)
            if channel.message_encoding != "json":
                fail(f"{topic} is encoded as {channel.message_encoding}")
            if message.log_time % PERIOD_NS != 0 or message.publish_time != message.log_time:
                fail(f"{topic}: time {message.log_time} ns is not on the 5 ms grid")
            if topic in last_time and message.log_time <= last_time[topic]:
                fail(f"{topic}: time goes back at {message.log_time} ns")
            last_time[topic] = message.log_time
            counts[topic] = counts.get(topic, 0) + 1
            data = json.loads(message.data)
            first.setdefault(topic, data)
            if topic == "/joint_states":
                n = len(data["name"])
                if n < 20 or any(len(data[k]) != n for k in ("position", "velocity", "effort")):
                    fail(f"/joint_states arrays disagree: {n} names")
    for topic in EVERY_CYCLE:
        if counts.get(topic) != cycles:
            fail(f"{topic} has {counts.get(topic)} messages, not one per cycle ({cycles})")
    if summary.statistics.message_count != sum(counts.values()):
        fail("the summary's message count disagrees with the messages")
    if counts.get("/contacts/left_foot") != cycles:
        fail("the support foot's wrench is not in every cycle")
    right = counts.get("/contacts/right_foot", 0)
    if not 0 < right < cycles:
        fail(f"the released foot's wrench has {right} messages of {cycles}")
    if last_time["/joint_states"] != (cycles - 1) * PERIOD_NS:
        fail(f"the last cycle is at {last_time['/joint_states']} ns")
    weight = first["/contacts/left_foot"]["force"]["z"] + first["/contacts/right_foot"]["force"]["z"]
    if not 200.0 < weight < 2000.0:
        fail(f"the feet do not carry the robot at the start: {weight} N")
    if not 0.3 < first["/base_pose"]["pose"]["position"]["z"] < 1.5:
        fail("the base is not at a standing height")
    print(f"ok: {sum(counts.values())} messages on {len(counts)} topics")


main()
