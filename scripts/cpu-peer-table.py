#!/usr/bin/env python3
"""The table of scripts/cpu-peer.sh: time x MSE (seconds per sample per pixel times the
variance, the reference's noise removed) of Mitsuba's llvm_ad_rgb and of each pathregen
setting, and pathregen's time to an equal error as a multiple of Mitsuba's.

Run in the folder cpu-peer.sh wrote (mitsuba-N.txt, mitsuba-N-compare.txt, study.json).
"""
import glob
import json
import re
import sys

REFERENCE_RMSE = 0.0014  # the 16k reference's own RMSE (its README)


def mitsuba_rows():
    rows = []
    for txt in sorted(glob.glob("mitsuba-*[0-9].txt"), key=lambda f: int(re.findall(r"\d+", f)[0])):
        spp = int(re.findall(r"\d+", txt)[0])
        log = open(txt).read()
        res = re.search(r"res=(\d+)x(\d+)", log)
        steady = re.search(r"([\d.]+) Msamples/s steady-state", log)
        overall = re.search(r"throughput ([\d.]+) Msamples/s overall", log)
        rmse = re.search(r"rmse \(all\)\s+([\d.]+)", open(txt.replace(".txt", "-compare.txt")).read())
        if not (res and overall and rmse):
            sys.exit(f"cpu-peer-table: {txt} or its -compare.txt lacks the figures")
        pixels = int(res.group(1)) * int(res.group(2))
        rate = float((steady or overall).group(1)) * 1e6
        seconds = spp * pixels / rate
        mse = float(rmse.group(1)) ** 2 - REFERENCE_RMSE**2
        rows.append((f"Mitsuba llvm_ad_rgb, {spp} spp", seconds, spp, mse ** 0.5 if mse > 0 else 0.0,
                     seconds * mse, rate / 1e6))
    return rows


def main():
    mitsuba = mitsuba_rows()
    study = json.load(open("study.json"))
    print(f"Device: {study['device']} ({study['driver']}); {study['width']}x{study['height']}; "
          f"reference noise removed ({REFERENCE_RMSE} RMSE for Mitsuba, the study's own estimate for pathregen)")
    print()
    print("| renderer | seconds | spp | RMSE | time x MSE (s) | Msamples/s |")
    print("|---|---|---|---|---|---|")
    for name, seconds, spp, rmse, tv, rate in mitsuba:
        print(f"| {name} | {seconds:.2f} | {spp} | {rmse:.5f} | {tv:.3e} | {rate:.2f} |")
    best = {}
    for s in study["settings"]:
        point = s["curve"][-1]  # the largest budget: the least noisy estimate of V
        m = point["metrics"]
        tv = point["seconds"] * m["rmse"] ** 2
        best[s["name"]] = tv
        rate = point["spp"] * study["width"] * study["height"] / point["seconds"] / 1e6
        print(f"| pathregen {s['name']} | {point['seconds']:.2f} | {point['spp']} | {m['rmse']:.5f} | "
              f"{tv:.3e} | {rate:.2f} |")
    mitsuba_tv = mitsuba[-1][4]
    print()
    print(f"Time to equal error, as a multiple of Mitsuba's (its {mitsuba[-1][2]}-spp figure):")
    print()
    print("| pathregen setting | x Mitsuba |")
    print("|---|---|")
    for name, tv in best.items():
        print(f"| {name} | {tv / mitsuba_tv:.2f} |")


if __name__ == "__main__":
    main()
