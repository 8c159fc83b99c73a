"""A process that writes a run to a store on command, as ``graspbo optimize`` would.

Usage: ``python store_writer.py STORE RUN``; each line ``append N`` on standard input appends N
trials (committed), ``finish`` ends the run; each command is answered ``ok`` on standard output.
"""

from __future__ import annotations

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from fake_runs import fake_trial

from graspbo.store import RunStore


def main() -> None:
    """Create the run and obey the commands on standard input until it closes."""
    store_path, run = sys.argv[1], sys.argv[2]
    with RunStore(store_path) as store:
        store.create_run(run, {"kind": "optimize", "n_init": 3, "object": "mug"}, seed=1)
        index = 0
        for line in sys.stdin:
            command = line.split()
            if command[0] == "append":
                for _ in range(int(command[1])):
                    store.append_trial(run, fake_trial(index, n_init=3))
                    index += 1
            elif command[0] == "finish":
                store.finish_run(run)
            print("ok", flush=True)


if __name__ == "__main__":
    main()
