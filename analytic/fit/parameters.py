"""The parameters a fit can free, by name: a registry over the fields of
:class:`~analytic.core.params.VehicleParams` and of :class:`~analytic.reduced.forms.ModelForm`,
with their bounds, scales and optional Gaussian priors."""

from __future__ import annotations

import dataclasses
import math
import types
from collections.abc import Callable, Mapping, Sequence

from analytic.core.errors import ParameterError
from analytic.core.params import NUM_WHEELS, VehicleParams
from analytic.core.rollers import roller_mass_properties
from analytic.reduced.forms import ModelForm

Getter = Callable[[VehicleParams, ModelForm], float]
Setter = Callable[[VehicleParams, ModelForm, float], tuple[VehicleParams, ModelForm]]
Limits = Callable[[VehicleParams], tuple[float, float]]


@dataclasses.dataclass(frozen=True)
class FitParameter:
    """One parameter a fit can free.

    Attributes:
      name: Its name on the command line and in every output (the field's name).
      unit: SI unit, e.g. ``"kg m^2"``.
      description: What it is, one line.
      get: Its value in a vehicle and form.
      set: The vehicle and form with it changed (both frozen: copies).
      limits: Its physically valid range in a vehicle, (low, high); a fit keeps it inside.
      floor: The smallest scale of the parameter [its unit]: the optimiser works in
        (p - p_0) / max(|p_0|, floor), so a parameter whose starting value is 0 (a friction,
        a centre-of-mass offset) still has a size.
    """

    name: str
    unit: str
    description: str
    get: Getter
    set: Setter
    limits: Limits
    floor: float

    def scale(self, params: VehicleParams, form: ModelForm) -> float:
        """The parameter's size at a starting point: max(|p_0|, floor) [its unit]."""
        return max(abs(self.get(params, form)), self.floor)


def _field(name: str, unit: str, description: str, limits: Limits,
           floor: float) -> FitParameter:
    return FitParameter(
        name=name, unit=unit, description=description,
        get=lambda p, f: float(getattr(p, name)),
        set=lambda p, f, v: (p.replace(**{name: v}), f),
        limits=limits, floor=floor)


def _friction(wheel: int | None) -> FitParameter:
    def get(p: VehicleParams, f: ModelForm) -> float:
        return float(p.f[0 if wheel is None else wheel])

    def put(p: VehicleParams, f: ModelForm, v: float) -> tuple[VehicleParams, ModelForm]:
        if wheel is None:
            return p.replace(f=(v,) * NUM_WHEELS), f
        forces = list(p.f)
        forces[wheel] = v
        return p.replace(f=tuple(forces)), f

    which = "every wheel (one value)" if wheel is None else f"wheel {wheel + 1}"
    return FitParameter(
        name="f" if wheel is None else f"f{wheel + 1}", unit="N",
        description=f"Coulomb axle friction force of {which}; torque r f",
        get=get, set=put, limits=lambda p: (0.0, math.inf), floor=0.1)


def form_multiplier(field: str, description: str, *, low: float = 0.0,
                    high: float = math.inf) -> FitParameter:
    """A :class:`FitParameter` for a float field of :class:`ModelForm` (an effective
    multiplier of a form that has one), to :func:`register_parameter`.

    Raises:
      ParameterError: ``ModelForm`` has no such field.
    """
    if field not in {f.name for f in dataclasses.fields(ModelForm)}:
        raise ParameterError("field", field, "must be a field of ModelForm")
    return FitParameter(
        name=field, unit="1", description=description,
        get=lambda p, f: float(getattr(f, field)),
        set=lambda p, f, v: (p, dataclasses.replace(f, **{field: v})),  # type: ignore[arg-type]
        limits=lambda p: (low, high), floor=1.0)


def _offset(axis: str) -> Limits:
    return lambda p: (-getattr(p, "a" if axis == "x" else "b"),
                      getattr(p, "a" if axis == "x" else "b"))


_POSITIVE: Limits = lambda p: (0.0, math.inf)  # noqa: E731

_REGISTRY: dict[str, FitParameter] = {
    par.name: par for par in (
        _field("m_b", "kg", "chassis mass", _POSITIVE, 1e-3),
        _field("I_b", "kg m^2", "chassis yaw inertia about its centre of mass", _POSITIVE,
               1e-4),
        _field("com_x", "m", "centre-of-mass offset from G along X_R", _offset("x"), 0.01),
        _field("com_y", "m", "centre-of-mass offset from G along Y_R", _offset("y"), 0.01),
        _field("I_w", "kg m^2", "wheel spin inertia about its axle", _POSITIVE, 1e-6),
        _field("m_roller", "kg", "roller mass, which sets the roller spin inertia "
               "(used by forms with roller_inertia)",
               lambda p: (0.0, p.m_w / p.n_rollers), 1e-4),
        _friction(None),
        *(_friction(i) for i in range(NUM_WHEELS)),
    )}

PARAMETERS: Mapping[str, FitParameter] = types.MappingProxyType(_REGISTRY)
"""Every parameter a fit can free, by name (a read-only view of the registry that
:func:`register_parameter` extends)."""


def register_parameter(parameter: FitParameter) -> None:
    """Add a parameter (a form's effective multiplier, :func:`form_multiplier`) to
    :data:`PARAMETERS`.

    Raises:
      ParameterError: the name is taken.
    """
    if parameter.name in _REGISTRY:
        raise ParameterError("parameter", parameter.name, "is already registered")
    _REGISTRY[parameter.name] = parameter


def get_parameter(name: str) -> FitParameter:
    """The parameter ``name``.

    Raises:
      ParameterError: unknown name; the message lists the valid ones.
    """
    if name not in _REGISTRY:
        raise ParameterError("params", name, f"must be one of {', '.join(_REGISTRY)}")
    return _REGISTRY[name]


@dataclasses.dataclass(frozen=True)
class Prior:
    """A Gaussian prior on one parameter: p ~ N(mean, sigma^2).

    Attributes:
      mean: Prior mean [the parameter's unit].
      sigma: Prior standard deviation (> 0) [the parameter's unit].
    """

    mean: float
    sigma: float

    def __post_init__(self) -> None:
        if not (isinstance(self.mean, (int, float)) and math.isfinite(self.mean)):
            raise ParameterError("prior mean", self.mean, "must be a finite number")
        if not (isinstance(self.sigma, (int, float)) and math.isfinite(self.sigma)
                and self.sigma > 0):
            raise ParameterError("prior sigma", self.sigma, "must be a finite number > 0")


@dataclasses.dataclass(frozen=True)
class Selection:
    """Which parameters a fit frees, their bounds and priors.

    Attributes:
      names: The freed parameters, by :data:`PARAMETERS` name, in order; no repeats, and
        ``f`` (one friction for every wheel) not with ``f1``..``f4``.
      bounds: Name -> (low, high) narrowing the physical limits [its unit].
      priors: Name -> :class:`Prior`.
    """

    names: tuple[str, ...]
    bounds: Mapping[str, tuple[float, float]] = dataclasses.field(
        default_factory=lambda: types.MappingProxyType({}))
    priors: Mapping[str, Prior] = dataclasses.field(
        default_factory=lambda: types.MappingProxyType({}))

    def __post_init__(self) -> None:
        names = tuple(self.names)
        if not names:
            raise ParameterError("params", names, "name at least one parameter to fit")
        for name in names:
            get_parameter(name)
        if len(set(names)) != len(names):
            raise ParameterError("params", list(names), "names a parameter twice")
        if "f" in names and any(f"f{i + 1}" in names for i in range(NUM_WHEELS)):
            raise ParameterError("params", list(names), "f (every wheel) and f1..f4 (one "
                                 "wheel each) set the same friction; name one or the other")
        for kind, mapping in (("bounds", self.bounds), ("priors", self.priors)):
            for name in mapping:
                if name not in names:
                    raise ParameterError(kind, name, f"is not a fitted parameter "
                                         f"({', '.join(names)})")
        for name, (low, high) in self.bounds.items():
            if not (math.isfinite(low) or math.isfinite(high)) or not low < high:
                raise ParameterError(f"bounds[{name}]", (low, high), "must be low < high")
        object.__setattr__(self, "names", names)
        object.__setattr__(self, "bounds", types.MappingProxyType(dict(self.bounds)))
        object.__setattr__(self, "priors", types.MappingProxyType(dict(self.priors)))

    @property
    def parameters(self) -> tuple[FitParameter, ...]:
        """The freed parameters, in order."""
        return tuple(get_parameter(n) for n in self.names)

    def limits(self, params: VehicleParams) -> list[tuple[float, float]]:
        """The (low, high) of each freed parameter: its physical limits narrowed by
        :attr:`bounds`."""
        out = []
        for par in self.parameters:
            low, high = par.limits(params)
            b_low, b_high = self.bounds.get(par.name, (-math.inf, math.inf))
            out.append((max(low, b_low), min(high, b_high)))
        return out

    def values(self, params: VehicleParams, form: ModelForm) -> list[float]:
        """The freed parameters' values in a vehicle and form."""
        return [par.get(params, form) for par in self.parameters]

    def apply(self, params: VehicleParams, form: ModelForm,
              values: Sequence[float]) -> tuple[VehicleParams, ModelForm]:
        """The vehicle and form with the freed parameters set to ``values``.

        Raises:
          ParameterError: a value the vehicle refuses (its own check names it).
        """
        for par, value in zip(self.parameters, values, strict=True):
            params, form = par.set(params, form, float(value))
        return params, form


def roller_spin_inertia(params: VehicleParams) -> float:
    """Spin inertia of one roller about its own axis, I_axial [kg m^2], which ``m_roller``
    sets (:func:`analytic.core.rollers.roller_mass_properties`)."""
    return roller_mass_properties(params).I_axial
