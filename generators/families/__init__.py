"""Every family module; importing this package registers them all (controls first)."""
from . import controls, cylinders, fans, clusters, rbox, kettner, polytopes  # noqa: F401
