"""Objects to grasp: the catalogue and loading, their meshes, and the URDFs written for them."""


class ObjectNotFoundError(ValueError):
    """An object name or path could not be resolved to loadable geometry."""


class ObjectPlacementError(ValueError):
    """The object did not come to rest on the table (it fell off, or sank through it)."""
