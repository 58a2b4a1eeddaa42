"""gici-fw --profile and tools/profile-report on a gici-sim folder.

What is simulated: gici-sim's default 220 s open-sky car drive (seed 3, IMU at
100 Hz), replayed in scaled real time (SPEED: 20, or 4 for sanitizer and
emulated builds) so that the export thread runs on its own and its latency is
measured.

    profile_report_test.py GICI_SIM GICI_FW PROFILE_REPORT WORK_DIR SPEED [EMULATOR...]
"""

import json
import os
import shutil
import subprocess
import sys

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
PLOTS = ("export_latency.png", "solve_time.png", "rings.png", "threads_cpu.png", "drops.png")
failures = []


def check(condition, message):
    if not condition:
        failures.append(message)
        print(f"FAIL: {message}")


def run(cmd, **kw):
    return subprocess.run(cmd, capture_output=True, text=True, timeout=600, **kw)


def test_profile(gici_sim, gici_fw, report, work, speed, emulator):
    sim = os.path.join(work, "sim")
    r = run(emulator + [gici_sim, "--seed", "3", "-q", "-o", sim])
    check(r.returncode == 0, f"gici-sim exit {r.returncode}: {r.stderr}")
    profile = os.path.join(work, "profile.json")
    r = run(emulator + [gici_fw, "--replay", sim, "--speed", speed, "--profile", profile])
    check(r.returncode == 0, f"gici-fw exit {r.returncode}: {r.stderr}")
    with open(profile, encoding="utf-8") as f:
        data = json.load(f)
    check(data.get("format") == "gici-fw profile", "format key")
    lat = data["export_latency"]
    check(lat["measured"] is True, f"latency measured at --speed {speed}")
    # 100 Hz from the first navigable state (the estimator aligns for about
    # 23 s) to the end of the 220 s drive: about 19 700 samples.
    check(19000 < lat["samples"] < 22000, f"latency samples {lat['samples']}")
    check(sum(b["count"] for b in lat["bins"]) == lat["samples"], "latency bins add up")
    check(0 < lat["p50_us"] <= lat["p99_us"], "p50 <= p99")
    check(lat["max_us"] <= lat["p99_us"] * 1e6 and lat["max_us"] > 0, "max latency")
    solve = data["gnss_ins_solve"]
    check(solve["samples"] == solve["epochs"] and solve["epochs"] > 150,
          f"solve histogram: {solve['samples']} of {solve['epochs']} epochs")
    check(solve["budget_us"] == 50000, f"solve budget {solve['budget_us']} us (LcConfig 0.05 s)")
    rings = {x["name"]: x for x in data["rings"]}
    check(set(rings) == {"gnss_bytes", "imu_samples", "export", "pps"}, f"rings {sorted(rings)}")
    for name, x in rings.items():
        check(0 < x["high_water"] <= x["capacity"], f"ring {name} high water {x}")
    check(rings["pps"]["capacity"] == 64 and rings["pps"]["pushed"] >= 200, f"pps {rings['pps']}")
    threads = {t["name"]: t["cpu_s"] for t in data["threads"]}
    check(set(threads) == {"receiver", "estimator", "imu", "pps", "export"},
          f"threads {sorted(threads)}")
    check(all(v > 0 for v in threads.values()), f"CPU times {threads}")
    # The threads that carry device data and the export allocate nothing from
    # their first step to their end (the estimator's Ceres solves do).
    allocs = {t["name"]: t["allocations"] for t in data["threads"]}
    for name in ("receiver", "imu", "pps", "export"):
        check(allocs.get(name) == 0, f"thread {name}: {allocs.get(name)} heap allocations")
    check(allocs.get("estimator", 0) > 0, f"estimator allocations {allocs.get('estimator')}")
    causes = {(d["stage"], d["cause"]) for d in data["drops"]}
    for key in (("export", "export ring overflow"), ("receiver", "bytes lost to a full ring"),
                ("imu", "BMI088 FIFO overflows"), ("pps", "pps ring overflow")):
        check(key in causes, f"drop counter {key}")

    plots = os.path.join(work, "plots")
    r = run([report, profile, "-o", plots])
    check(r.returncode == 0, f"profile-report exit {r.returncode}: {r.stderr}")
    check("export latency:" in r.stdout and "p99 <=" in r.stdout, f"summary: {r.stdout}")
    for name in PLOTS:
        path = os.path.join(plots, name)
        ok = os.path.exists(path)
        if ok:
            with open(path, "rb") as f:
                ok = f.read(8) == PNG_SIGNATURE and os.path.getsize(path) > 10000
        check(ok, f"{name}: a PNG of some size")
    print(r.stdout)


def test_bad_input(report, work):
    bad = os.path.join(work, "bad.json")
    with open(bad, "w", encoding="utf-8") as f:
        f.write('{"format": "something else"}')
    r = run([report, bad, "-o", os.path.join(work, "bad")])
    check(r.returncode == 1 and bad in r.stderr and "not a gici-fw profile" in r.stderr,
          f"bad profile: exit {r.returncode}, {r.stderr}")
    r = run([report, os.path.join(work, "none.json"), "-o", os.path.join(work, "bad")])
    check(r.returncode == 1 and "none.json" in r.stderr, f"missing file: {r.stderr}")


def main():
    gici_sim, gici_fw, report, work, speed = sys.argv[1:6]
    emulator = [a for a in sys.argv[6:] if a]
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    test_profile(gici_sim, gici_fw, report, work, speed, emulator)
    test_bad_input(report, work)
    passed = 0 if failures else 1
    print(f"{passed} passed, {1 - passed} failed")
    sys.exit(1 if failures else 0)


if __name__ == "__main__":
    main()
