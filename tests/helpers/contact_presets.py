"""The contact settings the tests run with, in one place.

Most tests use contact runs for their behaviour (shapes, files, checks), not for their
accuracy: they run the ``fast`` preset (2 ms), 8x fewer steps than the default
``reference`` (0.25 ms). Tests of accuracy claims name ``REFERENCE``.
"""

from mecanum_mj.model.params import ContactParams

FAST = ContactParams.preset("fast")
"""The ``fast`` preset: the default contact at 2 ms."""

REFERENCE = ContactParams.preset("reference")
"""The ``reference`` preset (equal to ``ContactParams()``)."""

FAST_FLAGS = ("--contact-preset", "fast")
"""Command-line options selecting :data:`FAST`."""

FAST_SWEEP = 'contact.preset = "fast"\n'
"""A sweep file's ``[base]`` line selecting :data:`FAST`."""
