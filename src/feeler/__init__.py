"""feeler — tactile terrain sensing for mobile robots.

A rod dragged over the ground or whiskers brushing it, turned into terrain classes, contact
distances, a pose estimate and motion commands.
"""

__version__ = "0.1.0"

__all__ = ["__version__"]
