"""Regenerate the reference traces tests/reference/traces/<scenario>.csv.

    .venv/bin/python tests/reference/generate.py [scenario ...]

One row per communication point (see reference.model for which inputs each row carries),
columns reference.model.TRACE_COLUMNS, values written with %.12g.
"""
from __future__ import annotations

import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent))

from reference import model, scenarios  # noqa: E402

TRACE_DIR = HERE / "traces"


def run(scn: scenarios.Scenario) -> dict:
    params = model.Params().with_overrides(**scn.overrides)
    return model.simulate_cs(params, scn.inputs, scn.step, scn.stop_time)


def write_csv(path: Path, data: dict) -> None:
    cols = model.TRACE_COLUMNS
    with open(path, "w", newline="\n") as f:
        f.write(",".join(cols) + "\n")
        n = len(data["time"])
        for i in range(n):
            f.write(",".join("%d" % data[c][i] if c == "mode" else "%.12g" % data[c][i]
                             for c in cols) + "\n")


def write_overrides(path: Path) -> None:
    """One line per scenario, `name key=value ...`, for readers without a Python (the Rust model
    test tests/model_traces.rs); the inputs of each row are in the CSV itself."""
    def fmt(v):
        return ("1" if v else "0") if isinstance(v, bool) else repr(v)
    with open(path, "w", newline="\n") as f:
        for scn in scenarios.SCENARIOS:
            f.write(" ".join([scn.name, f"step={scn.step!r}"]
                             + [f"{k}={fmt(v)}" for k, v in sorted(scn.overrides.items())]) + "\n")


def main(names: list[str]) -> int:
    TRACE_DIR.mkdir(exist_ok=True)
    todo = [scenarios.get(n) for n in names] if names else scenarios.SCENARIOS
    t_all = time.perf_counter()
    for scn in todo:
        t0 = time.perf_counter()
        data = run(scn)
        write_csv(TRACE_DIR / f"{scn.name}.csv", data)
        kinds = {}
        for _, kind, _ in data["events"]:
            kinds[kind] = kinds.get(kind, 0) + 1
        print(f"{scn.name:22s} {len(data['time']):5d} rows  {time.perf_counter() - t0:6.2f} s  "
              f"events {kinds}", flush=True)
    write_overrides(TRACE_DIR / "overrides.txt")
    print(f"total {time.perf_counter() - t_all:.1f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
