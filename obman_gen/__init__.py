"""obman-gen: synthetic images of hands grasping objects, with exact labels, in the ObMan format."""

__version__ = "0.1.0"
