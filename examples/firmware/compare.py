#!/usr/bin/env python3
"""The firmware's report against the desktop's results.

    compare.py REPORT DESKTOP_Q

REPORT is what the firmware printed under QEMU (format in src/main.rs). Every `d` line
must equal its record in fixtures/ale/golden/<seq>.digest (the files tests/ale_parity.rs
checks the desktop against), and every `q` line the Q-value `std-host infer` computed on
the desktop (DESKTOP_Q, f32 little-endian [6, 6]) within 1e-5. Prints the memory sizes
and instruction counts the firmware measured, and a one-line summary; exits 1 on any
mismatch.
"""

import pathlib
import struct
import sys

ROOT = pathlib.Path(__file__).resolve().parents[2]
GOLDEN = ROOT / "fixtures/ale/golden"
Q_TOLERANCE = 1e-5
HEADER, RECORD = 20, 29


def digest_records(seq):
    data = (GOLDEN / f"{seq}.digest").read_bytes()
    assert data[:8] == b"ALEDIGST", seq
    steps = struct.unpack_from("<I", data, 12)[0]
    return [struct.unpack_from("<QQiBiI", data, HEADER + i * RECORD) for i in range(steps)]


def main():
    report = pathlib.Path(sys.argv[1]).read_text().splitlines()
    desktop = pathlib.Path(sys.argv[2]).read_bytes()
    desktop_q = struct.unpack(f"<{len(desktop) // 4}f", desktop)
    states = (ROOT / "fixtures/torch/infer_states.u8").stat().st_size // (4 * 84 * 84)
    n_actions = len(desktop_q) // states

    problems = []
    golden = {}
    seen = {}
    q_count, q_max = 0, 0.0
    sizes, ticks = {}, {}
    for line in report:
        f = line.split()
        if not f:
            continue
        if f[0] == "d":
            seq, step = f[1], int(f[2])
            if seq not in golden:
                golden[seq] = digest_records(seq)
            got = (int(f[3], 16), int(f[4], 16), int(f[5]), int(f[6]), int(f[7]), int(f[8]))
            if step >= len(golden[seq]) or got != golden[seq][step]:
                problems.append(f"{seq} step {step}: firmware {got}, golden {golden[seq][step:step + 1]}")
            seen[seq] = seen.get(seq, 0) + 1
        elif f[0] == "q":
            state, action, value = int(f[1]), int(f[2]), float(f[3])
            want = desktop_q[state * n_actions + action]
            diff = abs(value - want)
            q_max = max(q_max, diff)
            q_count += 1
            if not diff <= Q_TOLERANCE:
                problems.append(f"Q(state {state}, action {action}): firmware {value!r}, desktop {want!r}")
        elif f[0] == "size":
            sizes[f[1]] = int(f[2])
        elif f[0] == "ticks":
            ticks.setdefault(f[1], []).append((int(f[2]), int(f[3])))

    for seq, records in golden.items():
        if seen.get(seq) != len(records):
            problems.append(f"{seq}: {seen.get(seq, 0)} of {len(records)} steps reported")
    if not golden:
        problems.append("no frame digests in the report")
    if q_count != len(desktop_q):
        problems.append(f"{q_count} of {len(desktop_q)} Q-values reported")
    if not report or not report[-1].startswith("PASS"):
        problems.append("the firmware did not report PASS")

    for what, n in sizes.items():
        print(f"  size of {what}: {n:,} B ({n / 2**20:.2f} MiB)")
    if "calibrate" in ticks:
        (insns, t), = ticks["calibrate"]
        per_tick = insns / t
        for what, runs in ticks.items():
            if what == "calibrate":
                continue
            count = sum(c for c, _ in runs)
            total = sum(t for _, t in runs) * per_tick
            print(f"  {what}: {total / count:,.0f} instructions each ({count} timed)")
    for p in problems[:10]:
        print("MISMATCH", p)
    frames = sum(seen.values())
    verdict = "FAIL" if problems else "PASS"
    print(
        f"firmware: {verdict}: {frames} frame digests ({', '.join(sorted(seen))}) equal the golden ones, "
        f"{q_count} Q-values within {q_max:.1e} of std-host infer (tolerance {Q_TOLERANCE:g}); "
        f"{len(problems)} mismatches"
    )
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
