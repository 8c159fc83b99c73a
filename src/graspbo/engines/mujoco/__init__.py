"""The MuJoCo world: the free-floating hand, the object and the table written as MJCF from the
project's own specs (:mod:`~graspbo.engines.mujoco.mjcf`), executed under the executor contract
(:class:`~graspbo.engines.mujoco.executor.MujocoExecutor`).

The hand is the generated CLASH or a described robot's hand, free-floating or on its arm (the
arm spec given to :meth:`~graspbo.engines.mujoco.executor.MujocoExecutor.build`). The pieces,
one job each (the object's convex parts are read from the same cached decomposition PyBullet
loads, by :mod:`graspbo.sim.objects.parts`): :mod:`~.mjcf` (the model text),
:mod:`~.described` (a described hand's bodies, converted from its URDF part),
:mod:`~.model_names` (the names and constants they share), :mod:`~.scene` (model, data, the
settled state and the queries), :mod:`~.closing` (the closure command), :mod:`~.contacts`
(hand-object contacts and Jacobians), :mod:`~.tactile` (taxel readings), :mod:`~.lift` (the lift
test), :mod:`~.references` (metric references), :mod:`~.render` (offscreen pictures).

MuJoCo picks its OpenGL backend when it is first imported; this package asks for EGL (headless)
unless ``MUJOCO_GL`` says otherwise, so pictures work without a display.
"""

import os

os.environ.setdefault("MUJOCO_GL", "egl")
