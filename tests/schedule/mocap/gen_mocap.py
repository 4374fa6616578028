"""Writes the motion-capture fixtures of tests/schedule/mocap_dance.sot: a small BVH file
(hips, chest and left arm, 31 frames at 10 Hz) and a marker CSV (both palms, same times).
Run from this directory: python3 gen_mocap.py"""
import math

HIERARCHY = """HIERARCHY
ROOT Hips
{
  OFFSET 0 0 0
  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation
  JOINT Chest
  {
    OFFSET 0 0 20
    CHANNELS 3 Zrotation Xrotation Yrotation
    JOINT LeftArm
    {
      OFFSET 0 18 25
      CHANNELS 3 Zrotation Xrotation Yrotation
      End Site
      {
        OFFSET 0 28 0
      }
    }
  }
}
MOTION
Frames: 31
Frame Time: 0.1
"""

rows = []
for k in range(31):
    t = k * 0.1
    hips = [0, 0, 90, 0, 0, 0]
    chest = [round(10 * math.sin(2 * math.pi * 0.25 * t), 4), 0, 0]
    arm = [round(-20 * math.sin(2 * math.pi * 0.5 * t), 4),
           round(15 * (1 - math.cos(2 * math.pi * 0.5 * t)), 4), 0]
    rows.append(" ".join(str(v) for v in hips + chest + arm))
with open("dance.bvh", "w") as f:
    f.write(HIERARCHY + "\n".join(rows) + "\n")

out = ["t,LHAND:x,LHAND:y,LHAND:z,RHAND:x,RHAND:y,RHAND:z"]
for k in range(31):
    t = round(k * 0.1, 4)
    lx = round(0.1 + 0.05 * math.sin(2 * math.pi * 0.5 * t), 4)
    out.append(f"{t},{lx},0.25,0.6,{lx},-0.25,0.6")
with open("markers.csv", "w") as f:
    f.write("\n".join(out) + "\n")
