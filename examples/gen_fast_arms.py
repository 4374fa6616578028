"""Generates fast_arms.csv, the arm trajectory of fast_arms.sot (run: python3 gen_fast_arms.py).

Shoulders swing in antiphase at 1 Hz with 0.5 rad amplitude around 0.1 rad (peak speed
3.1 rad/s, under the piece's 3.5 rad/s shoulder limit), elbows at -0.9 rad plus a 0.3 rad swing;
the swing starts and ends at the SRDF's half_sitting arms and fades in and out over 1 s with a
smoothstep.
Sampled at 100 Hz over 8 s. Angles in rad, time in s.
"""
import math

FREQUENCY = 1.0
DURATION = 8.0
RATE = 100


def fade(t):
    x = min(max(t, 0.0), 1.0, max(DURATION - t, 0.0))
    return x * x * (3.0 - 2.0 * x)


with open("fast_arms.csv", "w") as out:
    out.write("t,l_shoulder_pitch,r_shoulder_pitch,l_elbow,r_elbow\n")
    for i in range(int(DURATION * RATE) + 1):
        t = i / RATE
        phase = 2.0 * math.pi * FREQUENCY * t
        a = fade(t)
        ls = 0.1 + 0.5 * a * math.sin(phase)
        rs = 0.1 - 0.5 * a * math.sin(phase)
        le = -0.9 - 0.3 * a * (1.0 + math.sin(phase)) / 2.0
        re = -0.9 - 0.3 * a * (1.0 - math.sin(phase)) / 2.0
        out.write(f"{t:.2f},{ls:.6f},{rs:.6f},{le:.6f},{re:.6f}\n")
