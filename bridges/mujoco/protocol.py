"""The sot robot-bridge protocol, version 1, written from docs/bridge.md: datagram envelope,
HMAC-SHA256 tags, the replay window, and the message payloads. No MuJoCo in here, so that a
bridge for another Python-driven robot can reuse it."""

import hashlib
import hmac
import struct

MAGIC = b"SOTB"
VERSION = 1
HEADER = struct.Struct("<4sHBBQQQQI")  # 44 bytes
HEADER_LEN = HEADER.size
MAC_LEN = 32
FLAG_MAC = 1
REPLAY_WINDOW = 64

# Message types (header byte 6).
HELLO, ANNOUNCE, START, REFUSE, STATE, COMMAND, ESTOP, STOP, STOPPED = range(1, 10)

# Announce.modes bits and Command.mode bytes.
MODE_TORQUE, MODE_POSITION, MODE_MIXED = 1, 2, 4

# Stopped / Refuse reasons.
CLEAN_STOP, E_STOP, WATCHDOG, ROBOT_FAULT, MISMATCH, NOT_AT_START = range(1, 7)
REASON_NAMES = {
    CLEAN_STOP: "clean_stop",
    E_STOP: "estop",
    WATCHDOG: "watchdog",
    ROBOT_FAULT: "robot_fault",
    MISMATCH: "mismatch",
    NOT_AT_START: "not_at_start",
}

REJECTS = ("truncated", "malformed", "unauthenticated", "forged", "foreign", "replayed", "out_of_order")


class Reject(Exception):
    """A dropped datagram; `kind` is one of REJECTS."""

    def __init__(self, kind):
        super().__init__(kind)
        self.kind = kind


class Sealer:
    """The sending half: key, session token, sequence numbers from 1."""

    def __init__(self, key, session):
        self.key = key
        self.session = session
        self.seq = 1

    def seal(self, kind, t_send_ns, t_echo_ns, payload=b""):
        flags = FLAG_MAC if self.key else 0
        head = HEADER.pack(MAGIC, VERSION, kind, flags, self.session, self.seq, t_send_ns, t_echo_ns, len(payload))
        self.seq += 1
        body = head + payload
        if self.key:
            body += hmac.new(self.key, body, hashlib.sha256).digest()
        return body


class Opener:
    """The receiving half: key, expected session, replay window (RFC 4303 3.4.3), counts."""

    def __init__(self, key, session=None):
        self.key = key
        self.session = session
        self.highest = 0
        self.seen = 0
        self.rejects = dict.fromkeys(REJECTS, 0)

    def set_session(self, session):
        self.session = session
        self.highest = 0
        self.seen = 0

    def open(self, datagram, sequenced=True):
        """Returns (kind, session, seq, t_send_ns, t_echo_ns, payload) or raises Reject (counted)."""
        try:
            return self._check(datagram, sequenced)
        except Reject as reject:
            self.rejects[reject.kind] += 1
            raise

    def _check(self, d, sequenced):
        if len(d) < HEADER_LEN:
            raise Reject("truncated")
        magic, version, kind, flags, session, seq, t_send, t_echo, plen = HEADER.unpack_from(d)
        if magic != MAGIC or version != VERSION or flags & ~FLAG_MAC or not 1 <= kind <= 9:
            raise Reject("malformed")
        tag_len = MAC_LEN if flags & FLAG_MAC else 0
        body = HEADER_LEN + plen
        if len(d) < body + tag_len:
            raise Reject("truncated")
        if len(d) > body + tag_len:
            raise Reject("malformed")
        if self.key:
            if not tag_len:
                raise Reject("unauthenticated")
            expected = hmac.new(self.key, d[:body], hashlib.sha256).digest()
            if not hmac.compare_digest(expected, d[body:]):
                raise Reject("forged")
        if sequenced:
            if self.session is not None and session != self.session:
                raise Reject("foreign")
            self._window(seq)
        return kind, session, seq, t_send, t_echo, d[HEADER_LEN:body]

    def _window(self, seq):
        if seq == 0:
            raise Reject("malformed")
        if seq > self.highest:
            shift = seq - self.highest
            self.seen = 1 if shift >= REPLAY_WINDOW else ((self.seen << shift) | 1) & ((1 << REPLAY_WINDOW) - 1)
            self.highest = seq
            return
        age = self.highest - seq
        if age >= REPLAY_WINDOW or self.seen & (1 << age):
            raise Reject("replayed")
        self.seen |= 1 << age
        raise Reject("out_of_order")


def _name(name):
    raw = name.encode()
    if len(raw) > 255:
        raise ValueError(f"name `{name}` is longer than 255 bytes")
    return bytes([len(raw)]) + raw


def announce_payload(nonce, period_ns, model_hash, modes, nq, nv, imu, watchdog, joints, wrench_frames):
    """`joints`: (name, q_min, q_max, v_max, tau_max); `watchdog`: (repeat, hold, damp) periods;
    `imu`: None, or (base_estimated, the IMU frame's placement in the base link: x y z qx qy qz qw)."""
    imu_byte = 0 if imu is None else (1 if imu[0] else 2)
    out = struct.pack(
        "<QQ32sBBHHHHIII", nonce, period_ns, model_hash, modes, imu_byte, nq, nv,
        len(joints), len(wrench_frames), *watchdog,
    )
    for name, *limits in joints:
        out += _name(name) + struct.pack("<4d", *limits)
    for frame in wrench_frames:
        out += _name(frame)
    if imu is not None:
        out += struct.pack("<7d", *imu[1])
    return out


def read_hello(payload):
    if len(payload) != 8:
        raise Reject("malformed")
    return struct.unpack("<Q", payload)[0]


def read_start(payload, nq):
    """Returns (mode, q_start)."""
    if len(payload) != 8 + 8 * nq or payload[0] not in (MODE_TORQUE, MODE_POSITION, MODE_MIXED):
        raise Reject("malformed")
    q = struct.unpack_from(f"<{nq}d", payload, 8)
    if not all(abs(x) < float("inf") for x in q):
        raise Reject("malformed")
    return payload[0], list(q)


STATE_HEAD = struct.Struct("<QQQBBHIII")  # 40 bytes
STATE_IMU = 2  # State flags bit 1: the state carries an IMU reading


def state_payload(tick, t_ns, echo_delay_ns, rung, flags, missed, late, q, v, tau_measured, wrenches, imu=None):
    out = STATE_HEAD.pack(tick, t_ns, echo_delay_ns, rung, flags, 0, missed, late, 0)
    values = list(q) + list(v) + list(tau_measured) + list(wrenches) + (list(imu) if imu is not None else [])
    return out + struct.pack(f"<{len(values)}d", *values)


def read_command(payload, n):
    """Returns (tick, mode, rows) with rows[i] = (tau, q_ref, v_ref, kp, kd)."""
    if len(payload) != 16 + 40 * n:
        raise Reject("malformed")
    tick, mode = struct.unpack_from("<QB", payload)
    if mode not in (MODE_TORQUE, MODE_POSITION, MODE_MIXED):
        raise Reject("malformed")
    flat = struct.unpack_from(f"<{5 * n}d", payload, 16)
    rows = [flat[5 * i : 5 * i + 5] for i in range(n)]
    for tau, q_ref, v_ref, kp, kd in rows:
        if not all(abs(x) < float("inf") for x in (tau, q_ref, v_ref, kp, kd)):
            raise Reject("malformed")
        ok = {
            MODE_TORQUE: kp == 0.0 and kd == 0.0,
            MODE_POSITION: kp > 0.0 and kd >= 0.0,
            MODE_MIXED: kp >= 0.0 and kd >= 0.0,
        }[mode]
        if not ok:
            raise Reject("malformed")
    return tick, mode, rows
