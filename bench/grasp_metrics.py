"""Median time of the grasp analysis at 3, 12 and 48 contacts (m = 8 cone edges).

Prints a markdown table. Two contact layouts: ``spread`` draws contacts all over a sphere (every
primitive wrench is a hull vertex: the worst case for qhull); ``fingertips`` puts the contacts in
three 1 cm patches on a cylinder, as a three-finger hand's simulated fingertips report them.

Run: ``OMP_NUM_THREADS=1 .venv/bin/python bench/grasp_metrics.py [--repeats N]``
"""

from __future__ import annotations

import argparse
import os
import platform
import time

import numpy as np
import scipy

from graspbo.grasp import Contact, force_closure, grasp_metrics

CONTACT_COUNTS = (3, 12, 48)
EDGES = 8
MU = 0.5
TARGET_MS_AT_12 = 2.0


def spread_grasp(count: int, rng: np.random.Generator) -> tuple[list[Contact], float]:
    """Contacts on a 5 cm sphere with inward normals tilted by up to about 10 degrees."""
    directions = rng.normal(size=(count, 3))
    directions /= np.linalg.norm(directions, axis=1, keepdims=True)
    normals = -directions + rng.normal(scale=0.1, size=(count, 3))
    contacts = [Contact(position=0.05 * d, normal=n) for d, n in zip(directions, normals,
                                                                      strict=True)]
    return contacts, 0.05


def fingertip_grasp(count: int, rng: np.random.Generator) -> tuple[list[Contact], float]:
    """A thumb opposing two fingers on a 3.5 cm cylinder, ``count / 3`` points per patch."""
    contacts = []
    for finger, (angle, height) in enumerate(((0.0, 0.0), (np.pi - 0.6, 0.02),
                                              (np.pi + 0.6, 0.02))):
        for _ in range(max(1, count // 3)):
            a = angle + rng.normal(scale=0.1)
            position = np.array([0.035 * np.cos(a), 0.035 * np.sin(a),
                                 height + rng.normal(scale=0.004)])
            contacts.append(Contact(position=position,
                                    normal=np.array([-np.cos(a), -np.sin(a), 0.0]),
                                    finger=finger))
    return contacts, 0.11


def median_ms(function, repeats: int) -> float:
    function()  # warm-up
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        function()
        times.append(time.perf_counter() - start)
    return 1e3 * float(np.median(times))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=21)
    args = parser.parse_args()
    rng = np.random.default_rng(0)
    print(
        f"Machine: {platform.machine()} {platform.processor() or ''}, {os.cpu_count()} CPUs, "
        f"Python {platform.python_version()}, numpy {np.__version__}, scipy {scipy.__version__}, "
        f"OMP_NUM_THREADS={os.environ.get('OMP_NUM_THREADS', 'unset')}; "
        f"median of {args.repeats} runs, m = {EDGES}, mu = {MU}\n"
    )
    print("| layout | contacts | wrenches | force closure (ms) | all metrics + FC (ms) | FC? |")
    print("|---|---:|---:|---:|---:|---|")
    for name, build in (("spread", spread_grasp), ("fingertips", fingertip_grasp)):
        for count in CONTACT_COUNTS:
            contacts, scale = build(count, rng)
            center = np.zeros(3)
            jacobian = rng.normal(scale=0.05, size=(3 * len(contacts), 6))

            def closure(contacts=contacts, scale=scale, center=center):
                return force_closure(contacts, mu=MU, edges=EDGES, center=center,
                                     torque_scale=scale)

            def metrics(contacts=contacts, scale=scale, center=center, jacobian=jacobian):
                return grasp_metrics(contacts, mu=MU, edges=EDGES, center=center,
                                     torque_scale=scale, hand_jacobian=jacobian)

            result = metrics()
            print(
                f"| {name} | {len(contacts)} | {len(contacts) * EDGES} | "
                f"{median_ms(closure, args.repeats):.2f} | {median_ms(metrics, args.repeats):.2f} "
                f"| {'yes' if result.force_closure else 'no'} |"
            )
    print(f"\nTarget: all metrics + FC under {TARGET_MS_AT_12} ms at 12 contacts.")


if __name__ == "__main__":
    main()
