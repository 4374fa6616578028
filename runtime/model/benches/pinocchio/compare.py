#!/usr/bin/env python3
"""Times sot against Pinocchio (C++) on the same URDF and the same states, in the same run.

Usage, from the repository root, in a virtual environment with
`pip install pin cmeel-eigen cmeel-urdfdom-headers`:

    python3 runtime/model/benches/pinocchio/compare.py [--urdf models/humanoid30/humanoid30.urdf]
        [--base free-flyer] [--frame l_sole] [--samples 1001] [--rounds 2]

It compiles `timing.cpp` against the headers and libraries of the `pin` wheel (once, into
`target/pinocchio-timing/`), builds `sotc` in release mode, draws seeded random states with
Pinocchio, converts them to sot's joint order by name, and runs `sotc model bench --states` and the
C++ program alternately for `--rounds` rounds, keeping each side's lowest median per algorithm.
It prints the medians and the ratio sot / Pinocchio per algorithm. For CRBA and ABA, Pinocchio
is timed with both its LOCAL and WORLD conventions and the faster one is the baseline;
`crba_factor_solve` is CRBA, the tree-sparse factorisation and one solve with M.
"""

import argparse
import json
import math
import os
import subprocess
import sys
import sysconfig
import tempfile

import numpy as np
import pinocchio as pin

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.normpath(os.path.join(HERE, "..", "..", ".."))
STATES = 16
SEED = 1
# The definitions that Pinocchio's CMake configuration exports to its users.
DEFINES = [
    "-DBOOST_MPL_LIMIT_LIST_SIZE=30",
    "-DBOOST_MPL_LIMIT_VECTOR_SIZE=30",
    "-DBOOST_MPL_CFG_NO_PREPROCESSED_HEADERS",
    "-DBOOST_FUSION_INVOKE_MAX_ARITY=12",
    "-DPINOCCHIO_WITH_URDFDOM",
]
ALGORITHMS = [
    "forward_kinematics_with_frames", "joint_jacobians", "frame_jacobian", "rnea", "crba",
    "aba", "crba_factor_solve", "com_jacobian", "centroidal_map",
]


def build_timing():
    prefix = os.path.join(sysconfig.get_paths()["purelib"], "cmeel.prefix")
    source = os.path.join(HERE, "timing.cpp")
    out_dir = os.path.join(ROOT, "target", "pinocchio-timing")
    binary = os.path.join(out_dir, "timing")
    if os.path.exists(binary) and os.path.getmtime(binary) > os.path.getmtime(source):
        return binary
    os.makedirs(out_dir, exist_ok=True)
    inc = os.path.join(prefix, "include")
    lib = os.path.join(prefix, "lib")
    command = [
        "g++", "-std=c++17", "-O3", "-DNDEBUG", *DEFINES,
        f"-I{inc}", f"-I{inc}/eigen3", f"-I{inc}/urdfdom_headers", f"-I{inc}/urdfdom",
        source, "-o", binary, f"-L{lib}", "-lpinocchio_parsers", "-lpinocchio_default",
        "-lurdfdom_model", "-lboost_filesystem", "-lboost_serialization", "-lconsole_bridge",
        f"-Wl,-rpath,{lib}",
    ]
    print("compiling the Pinocchio timing program (a few minutes)...", file=sys.stderr)
    subprocess.run(command, check=True)
    return binary


def random_q(model, rng):
    q = np.zeros(model.nq)
    for j in model.joints[1:]:
        iq, kind = j.idx_q, j.shortname()
        if "FreeFlyer" in kind:
            q[iq:iq + 3] = rng.uniform(-1, 1, 3)
            quat = rng.normal(size=4)
            q[iq + 3:iq + 7] = quat / np.linalg.norm(quat)
        elif "Unbounded" in kind or "RUB" in kind:
            angle = rng.uniform(-math.pi, math.pi)
            q[iq:iq + 2] = [math.cos(angle), math.sin(angle)]
        else:
            lo, hi = model.lowerPositionLimit[iq], model.upperPositionLimit[iq]
            if not (np.isfinite(lo) and np.isfinite(hi) and lo < hi):
                lo, hi = -math.pi, math.pi
            q[iq] = rng.uniform(lo, hi)
    return q


def to_sot(model, sot_joints, q, v_like):
    """Reorders a Pinocchio q and velocity-sized vectors into sot's layout, by joint name."""
    by_name = {model.names[i]: j for i, j in enumerate(model.joints) if i > 0}
    q_sot, vs = [], [[] for _ in v_like]
    for joint in sot_joints:
        pj = by_name[joint["name"]]
        if joint["nq"] == 1 and pj.nq == 2:
            q_sot.append(math.atan2(q[pj.idx_q + 1], q[pj.idx_q]))
        else:
            q_sot.extend(q[pj.idx_q:pj.idx_q + pj.nq])
        for out, vec in zip(vs, v_like):
            out.extend(vec[pj.idx_v:pj.idx_v + pj.nv])
    return q_sot, vs


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--urdf", default="models/humanoid30/humanoid30.urdf")
    parser.add_argument("--base", choices=["fixed", "free-flyer"], default="free-flyer")
    parser.add_argument("--frame", default="l_sole")
    parser.add_argument("--samples", type=int, default=1001)
    parser.add_argument("--rounds", type=int, default=2)
    args = parser.parse_args()
    urdf = os.path.join(ROOT, args.urdf)

    timing = build_timing()
    subprocess.run(["cargo", "build", "--release", "-q", "-p", "sot-compiler"], cwd=ROOT, check=True)
    sotc = os.path.join(ROOT, "target", "release", "sotc")
    info = json.loads(subprocess.run(
        [sotc, "model", "info", urdf, "--base", args.base, "--format", "json"],
        check=True, capture_output=True, text=True).stdout)

    if args.base == "free-flyer":
        model = pin.buildModelFromUrdf(urdf, pin.JointModelFreeFlyer())
    else:
        model = pin.buildModelFromUrdf(urdf)
    rng = np.random.default_rng(SEED)
    states = []
    for _ in range(STATES):
        q = random_q(model, rng)
        v, a, tau = rng.uniform(-1, 1, model.nv), rng.uniform(-1, 1, model.nv), rng.uniform(-10, 10, model.nv)
        states.append((q, v, a, tau))

    with tempfile.TemporaryDirectory() as tmp:
        sot_states = os.path.join(tmp, "states.json")
        pin_states = os.path.join(tmp, "states.txt")
        converted = []
        for q, v, a, tau in states:
            q_sot, (v_sot, a_sot, tau_sot) = to_sot(model, info["joints"], q, [v, a, tau])
            converted.append({"q": q_sot, "v": v_sot, "a": a_sot, "tau": tau_sot})
        with open(sot_states, "w") as f:
            json.dump(converted, f)
        with open(pin_states, "w") as f:
            f.write(f"{len(states)} {model.nq} {model.nv}\n")
            for s in states:
                f.write(" ".join(repr(float(x)) for part in s for x in part) + "\n")

        best_sot, best_pin = {}, {}
        for _ in range(args.rounds):
            out = subprocess.run(
                [sotc, "model", "bench", urdf, "--base", args.base, "--states", sot_states,
                 "--frame", args.frame, "--samples", str(args.samples)],
                check=True, capture_output=True, text=True).stdout
            for k, t in json.loads(out)["median_ns"].items():
                best_sot[k] = min(t, best_sot.get(k, math.inf))
            out = subprocess.run(
                [timing, urdf, args.base, pin_states, args.frame, str(args.samples)],
                check=True, capture_output=True, text=True).stdout
            for k, t in json.loads(out).items():
                best_pin[k] = min(t, best_pin.get(k, math.inf))
    for k in ("crba", "aba"):
        best_pin[k] = min(best_pin[f"{k}_local"], best_pin[f"{k}_world"])

    print(f"{os.path.relpath(urdf, ROOT)}, base {args.base}, nq {model.nq}, nv {model.nv}, "
          f"{STATES} states, {args.samples} samples x 64 calls, best of {args.rounds} rounds")
    print(f"{'algorithm':<32} {'sot ns':>10} {'pinocchio ns':>13} {'ratio':>7}")
    worst = 0.0
    for k in ALGORITHMS:
        ratio = best_sot[k] / best_pin[k]
        worst = max(worst, ratio)
        print(f"{k:<32} {best_sot[k]:>10.0f} {best_pin[k]:>13.0f} {ratio:>7.2f}")
    print(f"pinocchio crba local/world: {best_pin['crba_local']:.0f}/{best_pin['crba_world']:.0f} ns, "
          f"aba local/world: {best_pin['aba_local']:.0f}/{best_pin['aba_world']:.0f} ns")
    print(f"worst ratio {worst:.2f} (target <= 1.5)")


if __name__ == "__main__":
    main()
