#!/usr/bin/env python3
"""Times sot's control cycle beside TSID's (C++) on the problem of TSID's Talos demo, in one run.

Usage, from the repository root, with the `libtsid` package installed (it has no wheel here, only a
source distribution: `pip install pin eiquadprog jrl-cmakemodules "cmeel[build]"`, then
`pip install --no-build-isolation libtsid`, about 8 minutes on 2 cores; `tests/benches/tsid/README.md`):

    python3 tests/benches/tsid/compare.py [--rounds 3]

It compiles `tsid_cycle.cpp` against the headers and libraries of the installed cmeel prefix
(once, into `target/tsid-timing/`), builds sot's bench `tsid_cycle` (`tests/benches/tsid_cycle.rs`,
the bench profile), and runs the two alternately for `--rounds` rounds on the same machine. Each
round runs the whole 10 s piece (2,000 cycles) on each side. It prints every round's medians and
p99s, then the median over the rounds of each side's median and p99, and the ratio sot / TSID.
"""

import argparse
import json
import os
import statistics
import subprocess
import sys
import sysconfig

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.normpath(os.path.join(HERE, "..", "..", ".."))
URDF = os.path.join(ROOT, "models", "public", "talos", "talos_full_v2.urdf")
SRDF = os.path.join(ROOT, "models", "public", "talos", "talos.srdf")
# The definitions that Pinocchio's CMake configuration exports to its users.
DEFINES = [
    "-DBOOST_MPL_LIMIT_LIST_SIZE=30",
    "-DBOOST_MPL_LIMIT_VECTOR_SIZE=30",
    "-DBOOST_MPL_CFG_NO_PREPROCESSED_HEADERS",
    "-DBOOST_FUSION_INVOKE_MAX_ARITY=12",
    "-DPINOCCHIO_WITH_URDFDOM",
]


def build_tsid_timing():
    prefix = os.path.join(sysconfig.get_paths()["purelib"], "cmeel.prefix")
    source = os.path.join(HERE, "tsid_cycle.cpp")
    out_dir = os.path.join(ROOT, "target", "tsid-timing")
    binary = os.path.join(out_dir, "tsid_cycle")
    if os.path.exists(binary) and os.path.getmtime(binary) > os.path.getmtime(source):
        return binary
    os.makedirs(out_dir, exist_ok=True)
    inc, lib = os.path.join(prefix, "include"), os.path.join(prefix, "lib")
    command = [
        "g++", "-std=c++17", "-O3", "-DNDEBUG", "-Wno-deprecated-declarations", *DEFINES,
        # Pinocchio 4 keeps its former header paths, which TSID includes, under `deprecated/`.
        f"-I{inc}", f"-I{inc}/pinocchio/deprecated", f"-I{inc}/eigen3",
        f"-I{inc}/urdfdom_headers", f"-I{inc}/urdfdom",
        source, "-o", binary, f"-L{lib}", "-ltsid", "-leiquadprog", "-lpinocchio_parsers",
        "-lpinocchio_default", "-lurdfdom_model", "-lboost_filesystem",
        "-lboost_serialization", "-lconsole_bridge", f"-Wl,-rpath,{lib}",
    ]
    print("compiling the TSID timing program (a minute or two)...", file=sys.stderr)
    subprocess.run(command, check=True)
    return binary


def build_sot_timing():
    out = subprocess.run(
        ["cargo", "bench", "-p", "sot-tests", "--bench", "tsid_cycle", "--no-run",
         "--message-format", "json"],
        cwd=ROOT, check=True, capture_output=True, text=True).stdout
    for line in out.splitlines():
        message = json.loads(line)
        if message.get("reason") == "compiler-artifact" and message.get("executable") \
                and message["target"]["name"] == "tsid_cycle":
            return message["executable"]
    sys.exit("cargo did not report the tsid_cycle bench's executable")


def run(command, cwd):
    out = subprocess.run(command, cwd=cwd, check=True, capture_output=True, text=True).stdout
    return json.loads(out.strip().splitlines()[-1])


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=3)
    args = parser.parse_args()
    tsid = build_tsid_timing()
    sot = build_sot_timing()
    rows = {"sot": [], "tsid": []}
    for round_ in range(args.rounds):
        ours = run([sot], os.path.join(ROOT, "tests"))
        theirs = run([tsid, URDF, SRDF], ROOT)
        rows["sot"].append(ours)
        rows["tsid"].append(theirs)
        print(f"round {round_ + 1}: sot median {ours['median_us']:.1f} µs, p99 "
              f"{ours['p99_us']:.1f} µs; TSID median {theirs['median_us']:.1f} µs, p99 "
              f"{theirs['p99_us']:.1f} µs")
    for side in ("sot", "tsid"):
        last = rows[side][-1]
        print(f"{side}: {json.dumps(last)}")
    medians = {side: statistics.median(r["median_us"] for r in rows[side]) for side in rows}
    p99s = {side: statistics.median(r["p99_us"] for r in rows[side]) for side in rows}
    print(f"median over {args.rounds} rounds: sot {medians['sot']:.1f} µs, TSID "
          f"{medians['tsid']:.1f} µs, ratio sot/TSID {medians['sot'] / medians['tsid']:.2f}; "
          f"p99 sot {p99s['sot']:.1f} µs, TSID {p99s['tsid']:.1f} µs, ratio "
          f"{p99s['sot'] / p99s['tsid']:.2f}")


if __name__ == "__main__":
    main()
