"""The sizes and build times of `antik view` pages: the four vendor arms of
example-robot-data (their visual meshes), 1000 sampled configurations each with
their targets, at the default triangle budget and at 20 000. Prints a Markdown
table (times: median of 5 runs). Needs ANTIK_ROBOT_DATA and a release build.

    python3 scripts/view_sizes.py
"""
import json
import os
import pathlib
import statistics
import subprocess
import tempfile
import time

ROOT = pathlib.Path(__file__).resolve().parents[1]
ANTIK = ROOT / "target/release/antik"
DATA = pathlib.Path(os.environ["ANTIK_ROBOT_DATA"])
ARMS = [("Panda", "panda_description/urdf/panda.urdf", "panda_hand_tcp"),
        ("UR5", "ur_description/urdf/ur5_robot.urdf", "tool0"),
        ("xArm7", "xarm_description/urdf/xarm7.urdf", "link7"),
        ("Kinova Jaco 2", "kinova_description/robots/kinova.urdf", "j2s6s200_end_effector")]


def scene(html):
    i = html.index('id="antik-data">') + len('id="antik-data">')
    return json.loads(html[i:html.index("</script>", i)].replace("<\\/", "</"))


def main():
    print("| arm | joints | triangle budget | pieces | triangles kept | page (MB) | build (s) |")
    print("|---|---|---|---|---|---|---|")
    with tempfile.TemporaryDirectory() as tmp:
        tmp = pathlib.Path(tmp)
        for name, urdf, tip in ARMS:
            q = tmp / "q.csv"
            robot = ["--robot", str(DATA / urdf), "--tip", tip]
            subprocess.run([ANTIK, "sample", *robot, "--poses", "1000", "--joints", "--out", q],
                           check=True, capture_output=True)
            for budget in (150_000, 20_000):
                out = tmp / "v.html"
                times = []
                for _ in range(5):
                    t0 = time.perf_counter()
                    subprocess.run([ANTIK, "view", *robot, "--solutions", q, "--poses", q,
                                    "--package-path", f"example-robot-data={DATA.parent}",
                                    "--triangles", str(budget), "--out", out],
                                   check=True, capture_output=True)
                    times.append(time.perf_counter() - t0)
                html = out.read_text()
                d = scene(html)
                meshes = [p["geometry"] for p in d["parts"] if p["geometry"]["kind"] == "mesh"]
                kept = sum(g["triangles"] for g in meshes)
                print(f"| {name} | {len(d['joints'])} | {budget} | {len(meshes)} | {kept} | "
                      f"{len(html) / 1e6:.2f} | {statistics.median(times):.2f} |")


if __name__ == "__main__":
    main()
