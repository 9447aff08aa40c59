"""Bounds on the work one request may ask for, checked before any work starts.

A run that would take days or fill the memory is refused with a message that names the
bound, instead of hanging or dying with a ``MemoryError`` (:func:`check_work`).
"""

from __future__ import annotations

from analytic.core.errors import check_integer, check_work

MAX_STEPS = 10_000_000
"""Most integration steps of one run (reduced or contact model): 1e4 s of the reduced
model at its 1 ms default, or 5000 s of the contact model at 0.5 ms, hours of work."""

MAX_SAMPLES = 2_000_000
"""Most recorded or logged samples of one run: each sample of a comparison holds a few
hundred floats for all its tracks, so 2e6 samples are about 4 GB."""

BYTES_PER_SAMPLE = 8 * 256
"""Rough memory of one logged sample of a comparison (every track's state, torques and
errors as float64) [bytes], for the message of a refused log rate."""


LARGEST_TIMESTEP = 0.01
"""The largest step any integrator of the package takes [s] (the contact model's and the
finite-roller model's upper bound): a refusal suggests a longer step only below it."""


def check_steps(name: str, value: object, duration: float, timestep: float) -> None:
    """Refuse a run of more than :data:`MAX_STEPS` steps of ``timestep`` over ``duration``."""
    valid = f"a duration of at most {MAX_STEPS * timestep:.6g} s at this timestep"
    if duration / MAX_STEPS <= LARGEST_TIMESTEP:
        valid += f", or a timestep of at least {duration / MAX_STEPS:.3g} s"
    check_work(name, value, duration / timestep, MAX_STEPS,
               f"steps (duration {duration:g} s / timestep {timestep:g} s)", valid=valid)


def check_samples(name: str, value: object, duration: float, rate: float) -> None:
    """Refuse a recording of more than :data:`MAX_SAMPLES` samples at ``rate`` over
    ``duration``."""
    count = duration * rate
    check_work(name, value, count, MAX_SAMPLES,
               f"samples (duration {duration:g} s x {rate:g} Hz, about "
               f"{count * BYTES_PER_SAMPLE / 1e9:.3g} GB)",
               valid=f"a rate of at most {MAX_SAMPLES / duration:.6g} Hz for this duration, "
                     f"or a duration of at most {MAX_SAMPLES / rate:.6g} s at this rate")


def check_more_steps(name: str, taken: int, more: int) -> None:
    """Refuse advancing a plant (a stepped model, one call at a time) by ``more`` steps
    when it has taken ``taken`` since its start: no run passes :data:`MAX_STEPS` in all;
    ``more`` must be a whole number >= 0."""
    check_integer(name, more, 0)
    check_work(name, more, taken + more, MAX_STEPS,
               f"steps since the start ({taken} taken, {more} more)",
               valid=f"at most {MAX_STEPS - taken} more steps")


__all__ = ["BYTES_PER_SAMPLE", "MAX_SAMPLES", "MAX_STEPS", "check_more_steps", "check_samples",
           "check_steps"]
