"""Objects to grasp: the catalogue and loading, their meshes, and the URDFs written for them."""


class ObjectNotFoundError(ValueError):
    """An object name or path could not be resolved to loadable geometry."""
