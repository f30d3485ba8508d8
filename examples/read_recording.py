"""Write a run's rerun recording (``run.rrd``) and read values back from it with rerun's reader.

``quadsim scenario NAME --rerun`` writes the same file; ``rerun run.rrd`` views it. Here the
file is opened as Arrow record batches (``rerun.chunk.RrdReader``) and the recorded rotor
forces are compared with the telemetry they came from. Without ``--out`` the file goes to a
temporary folder that is removed at the end.

    python examples/read_recording.py --duration 2 --out /tmp/quadsim_example
"""

from __future__ import annotations

import argparse
import tempfile
from pathlib import Path

import numpy as np
import pyarrow as pa
from rerun.chunk import RrdReader

import quadsim
from quadsim.sinks.recording import write_recording


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=4.0, help="simulated s")
    parser.add_argument(
        "--out", type=Path, help="folder for run.rrd, kept (default: a temp folder, removed)"
    )
    args = parser.parse_args()
    if args.out is not None:
        args.out.mkdir(parents=True, exist_ok=True)
        read_back(args.out, args.duration)
        return
    with tempfile.TemporaryDirectory(prefix="quadsim_") as folder:
        read_back(Path(folder), args.duration)


def read_back(out: Path, duration: float) -> None:
    """Write ``out/run.rrd`` of a ``duration`` s tilted-deck run and read it back."""
    result = quadsim.run("tilted_deck", duration=duration)
    path = out / "run.rrd"
    write_recording(result.telemetry, result.scenario, path)

    chunks = [c for c in RrdReader(path).stream().to_chunks() if c.entity_path == "/rotors/force"]
    static = pa.Table.from_batches([c.to_record_batch() for c in chunks if c.is_static])
    names = static.column("SeriesLines:names")[0].as_py()  # rotors, then the thrust limits
    table = pa.Table.from_batches([c.to_record_batch() for c in chunks if not c.is_static])
    times = table.column("sim_time").cast(pa.int64()).to_numpy() / 1e9
    values = np.array(table.column("Scalars:scalars").to_pylist())[np.argsort(times)]
    rotors = [i for i, name in enumerate(names) if name.startswith("rotor")]
    telemetry = quadsim.arrays(result)
    same = np.allclose(values[:, rotors], telemetry["rotor_force"], rtol=1e-6, atol=1e-6)
    print(f"series in /rotors/force: {', '.join(names)}")
    print(f"wrote {path} ({path.stat().st_size / 1e3:.0f} kB), {len(times)} rotor-force rows")
    print(f"rotor forces read back from the recording match the telemetry: {same}")


if __name__ == "__main__":
    main()
