"""MuJoCo as a robot behind the sot bridge protocol (docs/bridge.md).

    python bridges/mujoco/bridge.py models/humanoid30/humanoid30.urdf --port 9000

loads the URDF into MuJoCo (a free joint on the root link, a box under each sole, a floor),
waits for one controller (`sotc run PIECE.sot --backend udp://127.0.0.1:9000`), steps the plant
at 1 kHz (or the largest step under 1 ms that divides the period), enforces the safety contract
of safety.py whatever the controller sends, and writes the plant's own log (CSV) and summary
(JSON): base pose, feet, contact forces, CoM and the ZMP from MuJoCo's contact forces.
"""

import argparse
import hashlib
import json
import math
import random
import secrets
import socket
import sys
import time
import xml.etree.ElementTree as ET

import mujoco
import numpy as np

import protocol as P
import safety as S

# The smallest principal moment of inertia a body gets in MuJoCo (kg m²): a published point mass
# with a zero inertia is raised to it (see Plant), negligible beside any link's.
INERTIA_FLOOR = 1e-8


# The IMU of `--imu-only`: at the base link's origin, aligned with it (position, quaternion x y z w).
IMU_PLACEMENT = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0)

MODE_NAMES = {P.MODE_TORQUE: "torque", P.MODE_POSITION: "position", P.MODE_MIXED: "mixed"}


def parse_args(argv):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("urdf", help="the robot's URDF")
    p.add_argument("--host", default="127.0.0.1", help="address to bind (default: loopback only)")
    p.add_argument("--port", type=int, default=9000)
    p.add_argument("--period", type=float, default=0.005, help="control period in seconds (default 5 ms)")
    p.add_argument("--key-file", help="file with the pre-shared key in hex (required off loopback)")
    p.add_argument("--log", default="plant.csv", help="the plant-side log (CSV)")
    p.add_argument("--summary", default="plant.json", help="the plant-side summary (JSON)")
    p.add_argument("--pace", choices=["lockstep", "wall"], default="lockstep",
                   help="lockstep: a period waits for its command (up to --command-timeout); wall: periods follow the clock")
    p.add_argument("--command-timeout", type=float, default=0.2, help="lockstep: the wait for a command (s)")
    p.add_argument("--watchdog", default="5,0.5,1.0",
                   help="REPEAT_PERIODS,HOLD_SECONDS,DAMP_SECONDS of the fallback ladder")
    p.add_argument("--hold-gains", default="300,10", help="KP,KD of the posture hold (per joint)")
    p.add_argument("--damp-gain", type=float, default=10.0, help="KD of the damping (per joint)")
    p.add_argument("--foot", action="append", default=None, metavar="FRAME:LxW[@X,Y,Z]",
                   help="a sole: a link, its box size in metres and, optionally, the sole's centre in the "
                        "link's frame (default l_sole:0.23x0.13 and r_sole:0.23x0.13)")
    p.add_argument("--friction", type=float, default=0.8, help="sliding friction of soles and floor")
    p.add_argument("--armature", type=float, default=0.0,
                   help="rotor inertia added to every joint (kg m²; default 0, as a URDF gives none)")
    p.add_argument("--fall-height", type=float, default=None,
                   help="base height under which the robot has fallen (default: half the start height)")
    p.add_argument("--handshake-timeout", type=float, default=60.0)
    p.add_argument("--loss", type=float, default=0.0,
                   help="fault injection: drop this share of the datagrams received and of the states sent")
    p.add_argument("--delay", type=float, default=0.0, help="fault injection: extra latency before each state (s)")
    p.add_argument("--seed", type=int, default=1, help="seed of the fault injection")
    p.add_argument("--imu-only", action="store_true",
                   help="report an IMU at the base link's origin (orientation, angular velocity, proper "
                        "acceleration) and no base pose or twist: the controller estimates the base")
    return p.parse_args(argv)


def urdf_limits(urdf_text):
    """Per joint name: (q_min, q_max, v_max, tau_max) from the raw URDF <limit> elements."""
    limits = {}
    for joint in ET.fromstring(urdf_text).iter("joint"):
        lim = joint.find("limit")
        if joint.get("type") in ("revolute", "prismatic", "continuous") and lim is not None:
            inf = float("inf")
            lo = float(lim.get("lower", -inf)) if joint.get("type") != "continuous" else -inf
            hi = float(lim.get("upper", inf)) if joint.get("type") != "continuous" else inf
            limits[joint.get("name")] = (lo, hi, float(lim.get("velocity", inf)), float(lim.get("effort", inf)))
    return limits


class Plant:
    """The MuJoCo model built from the URDF, and the sizes and indices the protocol needs."""

    def __init__(self, urdf_path, period, feet, friction, armature=0.0):
        spec = mujoco.MjSpec.from_file(urdf_path)
        spec.compiler.fusestatic = False  # keep the sole and sensor frames as bodies
        root = spec.bodies[1]
        root.add_freejoint()
        spec.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
        substeps = max(1, math.ceil(period / 1e-3 - 1e-9))
        spec.option.timestep = period / substeps
        # MuJoCo needs every body's inertia positive definite; a published point mass with a zero
        # inertia (iCub's `l_ankle_2`) gets its eigenvalues raised to INERTIA_FLOOR (kg m²).
        self.inertias_raised = []
        for body in spec.bodies[1:]:
            full = np.array(body.fullinertia, dtype=float)
            if full.size != 6 or not np.all(np.isfinite(full)):
                # A diagonal inertia (with its own orientation `iquat`).
                diagonal = np.array(body.inertia, dtype=float)
                if body.mass > 0 and diagonal.size == 3 and diagonal.min() <= INERTIA_FLOOR:
                    body.inertia = np.maximum(diagonal, INERTIA_FLOOR)
                    self.inertias_raised.append(body.name)
                continue
            ixx, iyy, izz, ixy, ixz, iyz = full
            inertia = np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])
            w, vectors = np.linalg.eigh(inertia)
            if w.min() > INERTIA_FLOOR:
                continue
            w = np.maximum(w, INERTIA_FLOOR)
            fixed = vectors @ np.diag(w) @ vectors.T
            body.fullinertia = [fixed[0, 0], fixed[1, 1], fixed[2, 2], fixed[0, 1], fixed[0, 2], fixed[1, 2]]
            self.inertias_raised.append(body.name)
        # A rotor inertia on every joint (`--armature`): the URDF gives none, and a chain of
        # links without inertia (iCub's legs) needs one for MuJoCo's step to stay stable.
        if armature > 0:
            for joint in spec.joints:
                joint.armature = armature
        for geom in spec.geoms:  # only the soles touch the floor (see docs/bridge.md)
            geom.contype = 0
            geom.conaffinity = 0
        floor = spec.worldbody.add_geom()
        floor.name = "floor"
        floor.type = mujoco.mjtGeom.mjGEOM_PLANE
        floor.size = [0, 0, 1]
        floor.contype = 0
        floor.conaffinity = 1
        floor.friction = [friction, 0.005, 0.0001]
        self.feet = []
        self.offsets = []
        for frame, (length, width), offset in feet:
            body = spec.body(frame)
            if body is None:
                raise SystemExit(f"error: the URDF has no link `{frame}` for a sole\n  help: name the sole frames with --foot FRAME:LxW")
            box = body.add_geom()
            box.name = f"{frame}_box"
            box.type = mujoco.mjtGeom.mjGEOM_BOX
            box.size = [length / 2, width / 2, 0.005]
            box.pos = [offset[0], offset[1], offset[2] + 0.005]  # the bottom face on the sole plane
            box.friction = [friction, 0.005, 0.0001]
            box.mass = 0.0  # a contact surface, not a body: the URDF's masses stay exact
            box.contype = 1  # touches the floor, not the other sole
            box.conaffinity = 0
            self.feet.append((frame, length, width))
            self.offsets.append(np.array(offset, dtype=float))
        self.model = spec.compile()
        self.data = mujoco.MjData(self.model)
        self.substeps = substeps
        m = self.model
        self.root = root.name
        self.root_id = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, root.name)
        self.joints = [mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_JOINT, j) for j in range(m.njnt)
                       if int(m.jnt_type[j]) in (int(mujoco.mjtJoint.mjJNT_HINGE), int(mujoco.mjtJoint.mjJNT_SLIDE))]
        ids = [mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, n) for n in self.joints]
        self.jq = np.array([m.jnt_qposadr[j] for j in ids], dtype=int)
        self.jv = np.array([m.jnt_dofadr[j] for j in ids], dtype=int)
        self.foot_body = [mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, f) for f, _, _ in self.feet]
        self.foot_geom = [mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, f"{f}_box") for f, _, _ in self.feet]
        self.floor = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, "floor")
        self.mass = float(sum(m.body_mass))
        self.force6 = np.zeros(6)

    def place(self, q_robot):
        """Puts the plant at rest at the protocol's configuration (base xyz, quat xyzw, joints)."""
        d = self.data
        d.qpos[:] = 0
        d.qvel[:] = 0
        x, y, z, qx, qy, qz, qw = q_robot[:7]
        d.qpos[0:7] = [x, y, z, qw, qx, qy, qz]
        d.qpos[self.jq] = q_robot[7:]
        mujoco.mj_forward(self.model, d)

    def state(self):
        """(q, v) in the protocol's layout: base linear and angular velocity in the base frame."""
        d = self.data
        w, x, y, z = d.qpos[3:7]
        rot = d.xmat[self.root_id].reshape(3, 3)
        q = [*d.qpos[0:3], x, y, z, w, *d.qpos[self.jq]]
        v = [*(rot.T @ d.qvel[0:3]), *d.qvel[3:6], *d.qvel[self.jv]]
        return q, v

    def imu(self):
        """An IMU at the base link's origin, aligned with it: orientation x y z w, angular velocity
        and proper acceleration (the acceleration less gravity), both in the IMU frame."""
        d = self.data
        w, x, y, z = d.qpos[3:7]
        rot = d.xmat[self.root_id].reshape(3, 3)
        proper = rot.T @ (d.qacc[0:3] - self.model.opt.gravity)
        return [x, y, z, w, *d.qvel[3:6], *proper]

    def contacts(self):
        """Per foot the total normal force, and the ZMP (CoP on the floor) from all sole contacts."""
        m, d = self.model, self.data
        fz = [0.0] * len(self.feet)
        moment = np.zeros(2)
        total = 0.0
        for i in range(d.ncon):
            c = d.contact[i]
            geoms = (c.geom1, c.geom2)
            if self.floor not in geoms:
                continue
            other = c.geom2 if c.geom1 == self.floor else c.geom1
            if other not in self.foot_geom:
                continue
            mujoco.mj_contactForce(m, d, i, self.force6)
            world = c.frame.reshape(3, 3).T @ self.force6[:3]
            f = abs(world[2])
            fz[self.foot_geom.index(other)] += f
            moment += f * c.pos[:2]
            total += f
        zmp = moment / total if total > 1e-6 else np.array([math.nan, math.nan])
        return fz, zmp

    def support(self, fz):
        """Corners (xy) of the soles carrying more than 1 % of the weight."""
        d = self.data
        corners = []
        for k, (_, length, width) in enumerate(self.feet):
            if fz[k] < 0.01 * self.mass * 9.81:
                continue
            pos = d.xpos[self.foot_body[k]]
            rot = d.xmat[self.foot_body[k]].reshape(3, 3)
            for sx in (-0.5, 0.5):
                for sy in (-0.5, 0.5):
                    corners.append((pos + rot @ (self.offsets[k] + [sx * length, sy * width, 0]))[:2])
        return corners


def hull_margin(points, p):
    """Signed distance of `p` to the convex hull of `points` (positive inside), NaN if no hull."""
    pts = sorted(set((float(a), float(b)) for a, b in points))
    if len(pts) < 3 or not all(math.isfinite(x) for x in p):
        return math.nan

    def cross(o, a, b):
        return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])

    lower, upper = [], []
    for q in pts:
        while len(lower) >= 2 and cross(lower[-2], lower[-1], q) <= 0:
            lower.pop()
        lower.append(q)
    for q in reversed(pts):
        while len(upper) >= 2 and cross(upper[-2], upper[-1], q) <= 0:
            upper.pop()
        upper.append(q)
    hull = lower[:-1] + upper[:-1]  # counter-clockwise
    margin = math.inf
    for a, b in zip(hull, hull[1:] + hull[:1]):
        ex, ey = b[0] - a[0], b[1] - a[1]
        margin = min(margin, (ex * (p[1] - a[1]) - ey * (p[0] - a[0])) / math.hypot(ex, ey))
    return margin


class Link:
    """The UDP socket with the injected faults: datagram loss on receipt, latency on states."""

    def __init__(self, host, port, loss, delay, seed):
        self.sock = socket.socket(socket.AF_INET6 if ":" in host else socket.AF_INET, socket.SOCK_DGRAM)
        self.sock.bind((host, port))
        self.loss, self.delay = loss, delay
        self.rng = random.Random(seed)
        self.dropped = 0

    def recv(self, timeout):
        """A datagram and its sender, or (None, None) after `timeout` seconds (0: poll)."""
        self.sock.settimeout(timeout if timeout > 0 else 0.0)
        try:
            data, peer = self.sock.recvfrom(65535)
        except (socket.timeout, BlockingIOError, ConnectionRefusedError):
            return None, None
        if self.loss and self.rng.random() < self.loss:
            self.dropped += 1
            return None, None
        return data, peer

    def send(self, data, peer, delayed=False):
        """Sends a datagram; a state (`delayed`) after the injected latency, or not at all with
        the injected loss."""
        if delayed and self.delay:
            time.sleep(self.delay)
        if delayed and self.loss and self.rng.random() < self.loss:
            self.dropped += 1
            return
        try:
            self.sock.sendto(data, peer)
        except OSError:
            pass


def main(argv):
    args = parse_args(argv)
    with open(args.urdf, "rb") as f:
        urdf_bytes = f.read()
    key = None
    if args.key_file:
        with open(args.key_file) as f:
            key = bytes.fromhex(f.read().strip())
        if len(key) < 16:
            raise SystemExit("error: the key is shorter than 16 bytes\n  help: write 32 random bytes in hex")
    loopback = args.host in ("127.0.0.1", "::1", "localhost")
    if not loopback and key is None:
        raise SystemExit(f"error: `--host {args.host}` is not loopback and no key is given\n"
                         "  help: pass `--key-file FILE`, the controller's `--key-file` too")
    feet_args = args.foot or ["l_sole:0.23x0.13", "r_sole:0.23x0.13"]
    feet = []
    for spec in feet_args:
        frame, _, rest = spec.partition(":")
        size, _, at = rest.partition("@")
        length, _, width = size.partition("x")
        try:
            offset = [float(x) for x in at.split(",")] if at else [0.0, 0.0, 0.0]
            if len(offset) != 3:
                raise ValueError
            feet.append((frame, (float(length), float(width)), offset))
        except ValueError:
            raise SystemExit(f"error: `--foot {spec}` is not FRAME:LxW or FRAME:LxW@X,Y,Z\n"
                             "  help: e.g. --foot l_sole:0.23x0.13 or --foot left_ankle_roll_link:0.17x0.06@0.035,0,-0.035")
    if not (args.armature >= 0 and math.isfinite(args.armature)):
        raise SystemExit(f"error: `--armature {args.armature}` is not a rotor inertia\n  help: a number >= 0 in kg m²")
    plant = Plant(args.urdf, args.period, feet, args.friction, args.armature)
    m, d = plant.model, plant.data
    limits_by_name = urdf_limits(urdf_bytes)
    inf = float("inf")
    limits = [limits_by_name.get(n, (-inf, inf, inf, inf)) for n in plant.joints]
    n = len(plant.joints)
    repeat, hold_s, damp_s = (float(x) for x in args.watchdog.split(","))
    watchdog = (int(repeat), round(hold_s / args.period), round(damp_s / args.period))
    kp, kd = (float(x) for x in args.hold_gains.split(","))
    safety = S.Safety(limits, watchdog, [kp] * n, [kd] * n, [args.damp_gain] * n)
    nq, nv = 7 + n, 6 + n
    period_ns = round(args.period * 1e9)
    model_hash = hashlib.sha256(urdf_bytes).digest()

    link = Link(args.host, args.port, 0.0, 0.0, args.seed)  # the faults begin with the session
    if plant.inertias_raised:
        print(f"bridge: inertia raised to {INERTIA_FLOOR:g} kg m² on {', '.join(plant.inertias_raised)} "
              "(MuJoCo needs it positive)", flush=True)
    print(f"bridge: listening on {args.host}:{args.port} ({n} joints, period {args.period * 1e3:g} ms, "
          f"step {m.opt.timestep * 1e3:g} ms)", flush=True)
    epoch = time.monotonic_ns()

    def now():
        return time.monotonic_ns() - epoch + 1

    # The handshake: answer Hellos (the same nonce gets the same session) until a Start.
    hello_opener = P.Opener(key, 0)
    opener = P.Opener(key)
    sealer = None
    peer, nonce = None, None
    deadline = time.monotonic() + args.handshake_timeout
    start_q = None
    session_mode = None
    while start_q is None:
        left = deadline - time.monotonic()
        if left <= 0:
            raise SystemExit("error: no controller started a session before the handshake timeout")
        data, frm = link.recv(min(left, 0.5))
        if data is None:
            continue
        if len(data) > 6 and data[6] == P.HELLO:
            try:
                head = hello_opener.open(data, sequenced=False)
                if head[0] != P.HELLO or head[1] != 0:
                    raise P.Reject("malformed")
                hello_nonce = P.read_hello(head[5])
            except P.Reject:
                continue
            if hello_nonce != nonce or frm != peer:
                nonce, peer = hello_nonce, frm
                sealer = P.Sealer(key, secrets.randbits(63) | 1)
                opener.set_session(sealer.session)
            joints = [(name, *lim) for name, lim in zip(plant.joints, limits)]
            imu = (False, IMU_PLACEMENT) if args.imu_only else None
            payload = P.announce_payload(nonce, period_ns, model_hash, P.MODE_TORQUE | P.MODE_POSITION | P.MODE_MIXED,
                                         nq, nv, imu, watchdog, joints, [])
            link.send(sealer.seal(P.ANNOUNCE, now(), head[3], payload), frm)
            continue
        if peer is None or frm != peer:
            opener.rejects["foreign"] += 1
            continue
        try:
            kind, _, _, t_send, _, payload = opener.open(data)
        except P.Reject:
            continue
        if kind == P.REFUSE:
            print("bridge: the controller refused the handshake (see its error)", flush=True)
            return 5
        try:
            if kind != P.START:
                raise P.Reject("malformed")
            session_mode, start_q = P.read_start(payload, nq)
        except P.Reject:
            opener.rejects["malformed"] += 1
            continue
        peer_t = t_send

    plant.place(start_q)
    base_z0 = float(d.qpos[2])
    fall_height = args.fall_height if args.fall_height is not None else 0.5 * base_z0
    q, v = plant.state()
    safety.start(q[7:])
    link.loss, link.delay = args.loss, args.delay
    print(f"bridge: session started ({MODE_NAMES[session_mode]} mode)", flush=True)

    log = open(args.log, "w")
    foot_cols = ",".join(f"{f}_x,{f}_y,{f}_z,{f}_fz" for f, _, _ in plant.feet)
    log.write(f"t,tick,rung,base_x,base_y,base_z,base_qw,base_qx,base_qy,base_qz,{foot_cols},com_x,com_y,com_z,zmp_x,zmp_y,zmp_margin\n")
    period = args.period
    tau = [0.0] * n
    damping = [0.0] * n
    servoed = [False] * n  # the joints some taken command servoed on its references
    tick = 0
    command_arrival = 0
    transitions_wall = []
    last_taken_wall = time.monotonic()
    min_base = base_z0
    margins = []
    fell_at = None
    collapsed_at = None
    reason = None

    def handle(data, frm):
        """One datagram while running: a command offered to the ladder, or a stop."""
        nonlocal peer_t, command_arrival, last_taken_wall
        if frm != peer:
            opener.rejects["foreign"] += 1
            return False
        try:
            kind, _, _, t_send, _, payload = opener.open(data)
        except P.Reject:
            return False
        peer_t = t_send
        qj = plant.state()[0][7:]
        try:
            if kind == P.COMMAND:
                c_tick, c_mode, rows = P.read_command(payload, n)
                if c_mode != session_mode:
                    raise P.Reject("malformed")  # every command has the mode the Start chose
                command_arrival = now()
                taken = safety.offer(c_tick, rows, tick)
                if taken:
                    last_taken_wall = time.monotonic()
                    for i, row in enumerate(rows):
                        servoed[i] = servoed[i] or row[3] > 0.0 or row[4] > 0.0
                return taken
            if kind == P.STOP and not payload:
                safety.stop(tick, qj)
                return True
            if kind == P.ESTOP and not payload:
                safety.estop(tick, qj)
                return True
            raise P.Reject("malformed")
        except P.Reject as r:
            opener.rejects[r.kind] += 1
            return False

    while True:
        period_start = time.monotonic()
        before = len(safety.transitions)
        q, v = plant.state()
        imu = None
        if args.imu_only:
            # The robot knows its joints and its IMU only: the base entries are zeros.
            imu = plant.imu()
            q = [0.0] * 7 + q[7:]
            v = [0.0] * 6 + v[6:]
        payload = P.state_payload(tick, now(), now() - command_arrival if command_arrival else 0, safety.rung,
                                  P.STATE_IMU if imu is not None else 0,
                                  min(safety.missed_total, 2**32 - 1), min(safety.late, 2**32 - 1),
                                  q, v, [math.nan] * n, [], imu)
        link.send(sealer.seal(P.STATE, now(), peer_t, payload), peer, delayed=True)
        if safety.commanded():
            if args.pace == "wall":
                wait_end = period_start + period
            else:
                wait_end = time.monotonic() + args.command_timeout
            while True:
                left = wait_end - time.monotonic()
                if left <= 0:
                    break
                data, frm = link.recv(left)
                if data is None:
                    continue
                if handle(data, frm):
                    break
        else:
            while True:  # stops still arrive while falling back
                data, frm = link.recv(0)
                if data is None:
                    break
                handle(data, frm)
        safety.settle(tick, q[7:])
        for k in range(plant.substeps):
            safety.torque(d.qpos[plant.jq], d.qvel[plant.jv], tau, damping, k * m.opt.timestep)
            d.qfrc_applied[plant.jv] = tau
            m.dof_damping[plant.jv] = damping  # integrated implicitly by implicitfast
            mujoco.mj_step(m, d)
        for tr in safety.transitions[before:]:
            transitions_wall.append((tr, time.monotonic() - last_taken_wall))
        tick += 1
        # The plant's log: what MuJoCo's state says, not what the controller believes.
        fz, zmp = plant.contacts()
        margin = hull_margin(plant.support(fz), zmp)
        commanded = safety.rung in (S.ACTIVE, S.REPEAT)  # the piece is judged while it commands
        if math.isfinite(margin) and commanded:
            margins.append(margin)
        feet_vals = []
        for k in range(len(plant.feet)):
            sole = d.xpos[plant.foot_body[k]] + d.xmat[plant.foot_body[k]].reshape(3, 3) @ plant.offsets[k]
            feet_vals += [*sole, fz[k]]
        com = d.subtree_com[plant.root_id]
        row = [d.time, tick, safety.rung, *d.qpos[0:7], *feet_vals, *com, *zmp, margin]
        log.write(",".join(f"{x:.6g}" if isinstance(x, float) else str(x) for x in map(_plain, row)) + "\n")
        if commanded:
            min_base = min(min_base, float(d.qpos[2]))
        if not np.all(np.isfinite(d.qpos)):
            reason, fell_at = P.ROBOT_FAULT, d.time
            break
        if d.qpos[2] < fall_height and collapsed_at is None and fell_at is None:
            if safety.commanded():
                fell_at = d.time  # a fall under the controller's commands: the robot's fault
                reason = P.ROBOT_FAULT
                break
            collapsed_at = d.time  # after a stop or a fallback began: the ladder goes on
        if safety.rung == S.DISABLED:
            reason = {"clean_stop": P.CLEAN_STOP, "estop": P.E_STOP}.get(safety.cause, P.WATCHDOG)
            break
        if args.pace == "wall":
            time.sleep(max(0.0, period_start + period - time.monotonic()))
    log.close()
    link.send(sealer.seal(P.STOPPED, now(), peer_t, bytes([reason])), peer)
    rejects = {k: v for k, v in opener.rejects.items() if v}
    for k, v in hello_opener.rejects.items():
        if v:
            rejects[k] = rejects.get(k, 0) + v
    summary = {
        "reason": P.REASON_NAMES[reason],
        "mode": MODE_NAMES[session_mode],
        "base_reported": not args.imu_only,
        "servoed_joints": [name for name, s in zip(plant.joints, servoed) if s],
        "periods": tick,
        "duration": tick * period,
        "fell": fell_at is not None,
        "fell_at": fell_at,
        "collapsed_after_stop_at": collapsed_at,
        "base_height_start": base_z0,
        "base_height_min": min_base,
        "fall_height": fall_height,
        "zmp_margin_min": min(margins) if margins else None,
        "commands_missed": safety.missed_total,
        "commands_late": safety.late,
        "commands_ignored": safety.ignored,
        "clamps": safety.clamps,
        "rejected": rejects,
        "dropped_by_fault_injection": link.dropped,
        "watchdog_periods": {"repeat": watchdog[0], "hold": watchdog[1], "damp": watchdog[2]},
        "transitions": [
            {"tick": tr[0], "t": tr[0] * period, "from": S.RUNG_NAMES[tr[1]], "to": S.RUNG_NAMES[tr[2]],
             "cause": tr[3], "wall_since_last_command": wall}
            for tr, wall in transitions_wall
        ],
    }
    with open(args.summary, "w") as f:
        json.dump(summary, f, indent=2)
        f.write("\n")
    margin_text = f"{summary['zmp_margin_min'] * 1e3:.1f} mm" if margins else "n/a"
    if collapsed_at is not None:
        print(f"bridge: the base went below {fall_height:.3f} m at {collapsed_at:.3f} s, after the "
              "controller's commands had ended (the fallback ladder's damping)", flush=True)
    print(f"bridge: session ended: {summary['reason']} after {tick * period:.3f} s; "
          f"{'FELL at %.3f s' % fell_at if fell_at is not None else 'no fall'}; "
          f"base height min {min_base:.3f} m; ZMP margin min {margin_text}; "
          f"{safety.missed_total} periods without a command; rejected {rejects or 'none'}", flush=True)
    for tr, wall in transitions_wall:
        print(f"bridge: rung {S.RUNG_NAMES[tr[1]]} -> {S.RUNG_NAMES[tr[2]]} at tick {tr[0]} "
              f"({tr[3] or 'commands'}; {wall:.3f} s after the last command)", flush=True)
    return 0 if reason == P.CLEAN_STOP and fell_at is None else 1


def _plain(x):
    return float(x) if isinstance(x, (np.floating, float)) else int(x)


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
