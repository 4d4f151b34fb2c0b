"""The base model of everything a dossier gives: dossier sections and plugins' parameter models.

A dossier is untrusted input, so the models that validate it are strict:

* **finite numbers** — ``.nan``, ``.inf`` and ``-.inf`` are refused in every float field
  (pydantic's ``allow_inf_nan=False``), lists of floats included;
* **no coercion** — ``true`` is not a number (``hz: true``), ``"12"`` is neither a number
  nor ``12`` a text, ``3.0`` is not a whole number (pydantic's strict mode; a whole
  number is accepted where a float is expected);
* **ordinary magnitudes** — no number beyond ±1e9 (:data:`MAX_MAGNITUDE`), so that the
  arithmetic on it stays finite;
* **no unknown fields** (a misspelt field is an error, not silently ignored) and **frozen**
  instances.

Plugin authors: derive every ``params_model`` from :class:`ParamsModel` (a search
strategy's from :class:`gsi_assess.contract.SearchParams`, which derives from it) and use
:data:`Name` for names that end up in tables and figures, :data:`Date` for dates; your
fields then follow the same rules as the dossier's, with the same clear messages naming
the field. A field that must accept text for a date or coercion on purpose can say so
with ``Field(strict=False)``.
"""

from __future__ import annotations

import datetime as dt
from typing import Annotated, Any

from pydantic import AfterValidator, BaseModel, BeforeValidator, ConfigDict, Field, Strict, field_validator

from . import limits as _limits
from .errors import unsafe_characters


MAX_MAGNITUDE = 1e9
"""Largest magnitude a number of a dossier may have. Far beyond any quantity of a vehicle or a test in
the units of the trade (kg, N, rpm, g/s, km/h), and small enough that products and squares of such
numbers stay finite: 1e308 kg would make forces infinite and results NaN."""


def _beyond(value: Any) -> bool:
    return isinstance(value, float) and abs(value) > MAX_MAGNITUDE


class ParamsModel(BaseModel):
    """Strict, finite, frozen, closed: the base of every model that validates dossier content."""

    model_config = ConfigDict(extra="forbid", frozen=True, strict=True, allow_inf_nan=False)

    @field_validator("*", mode="after")
    @classmethod
    def _ordinary_magnitude(cls, value: Any) -> Any:
        """No number beyond ±:data:`MAX_MAGNITUDE`, alone or in a list."""
        if _beyond(value):
            raise ValueError(f"{value:g} is beyond ±{MAX_MAGNITUDE:g}, larger than any quantity this field can take")
        if isinstance(value, list):
            for i, item in enumerate(value):
                if _beyond(item):
                    raise ValueError(f"item {i} ({item:g}) is beyond ±{MAX_MAGNITUDE:g}, larger than any quantity "
                                     f"this field can take")
        return value

    def estimated_work(self, setting) -> list:
        """The work these parameters will cost, estimated before anything runs.

        :param setting: a :class:`~gsi_assess.workload.WorkSetting` (cycle length, gears, …).
        :returns: :class:`~gsi_assess.workload.WorkItem` objects, each in the unit of a limit of
            :mod:`gsi_assess.limits`; the pipeline sums them per limit and refuses the dossier when
            a total is above its limit. The default states no work: override it in a model whose
            parameters set the size of a computation (a search, a resampling, a Monte Carlo).
        """
        return []


def _check_name(value: str) -> str:
    if not value.strip():
        raise ValueError("a name must not be blank")
    if value != value.strip():
        raise ValueError("a name must not start or end with spaces (two names would look the same)")
    bad = unsafe_characters(value)
    if bad:
        raise ValueError(f"a name must not contain control or formatting characters (found {bad[0]!r})")
    limit = _limits.active().name_chars
    if len(value) > limit:
        raise ValueError(_limits.exceeded("name_chars", len(value), "the length of this name"))
    return value


Name = Annotated[str, AfterValidator(_check_name)]
"""A name shown in tables, figures and on the console (a schedule name, a cycle label): not blank, no
spaces around it, no control or bidi characters, at most ``name_chars`` characters (:mod:`gsi_assess.limits`)."""

Date = Annotated[dt.date, Strict(False)]
"""A date written ISO 8601 (``2026-12-12``): YAML dates are read as text, so this parses text."""


def _not_bool(value: Any) -> Any:
    if isinstance(value, bool):
        raise ValueError("true and false are not numbers")
    return value


NotBool = BeforeValidator(_not_bool)
"""For ``Literal`` numbers (``format_version: Literal[1]``): ``true`` equals 1 in Python, so a
``Literal[1]`` alone would accept it."""


class SearchParams(ParamsModel):
    """Base of every search strategy's ``params_model``: the fields the pipeline reads itself.

    Subclass it and add the strategy's own fields (with units in their
    descriptions); narrow ``strategy`` to a ``Literal`` of the registered name.
    Like every :class:`~gsi_assess.params.ParamsModel` it is strict, finite,
    frozen and closed, and its ``estimated_work`` states what a run will cost.
    """

    strategy: str = Field(description="Search strategy (the registered name).")
    cycle: str | None = Field(None, description="Cycle to search on (default: the dossier's first).")

    def proposed_names(self) -> list[str]:
        """Names of the schedules this search will propose (checked against the dossier's before anything
        runs); empty when it proposes none or cannot know them in advance."""
        return []
