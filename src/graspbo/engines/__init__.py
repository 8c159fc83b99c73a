"""Physics engines other than PyBullet, each behind the executor contract
(:class:`graspbo.executor.Executor`).

- :mod:`graspbo.engines.mujoco`: the free-floating hand in MuJoCo, from the same hand spec and
  the same convex parts of the object as the PyBullet world.

Nothing here is imported by ``import graspbo``; :func:`graspbo.world.build_world` imports an
engine when a world of it is built.
"""
