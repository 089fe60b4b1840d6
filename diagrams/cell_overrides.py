"""``FIELD=VALUE`` overrides of ``CellOptions`` fields, as the cell benchmarks' and the
campaign's ``--set`` take them: ``parse_overrides(["compliant_bins=false",
"sleep.rest_time=0.1", "jaw_pad_modulus=1e7"])``."""

from __future__ import annotations

from dataclasses import fields, replace

from diagrams.sleep import WAKE_RULES, SleepConfig
from diagrams.station import CellOptions, CellOptionsError


def parse_overrides(items) -> dict:
    """``["lazy_render=false", "sleep.rest_time=0.1", "jaw_pad_modulus=1e7"]`` ->
    CellOptions keyword values: boolean fields (true|false; the optional ones, e.g.
    ``standby``, also none: the mode's default), the optional numeric fields
    (NUMBER|none, in CellOptions' units, checked by CellOptions.validate) and the numeric
    fields of ``sleep`` (SleepConfig); a ValueError naming the item otherwise."""
    booleans = sorted(f.name for f in fields(CellOptions) if str(f.type) == "bool")
    # true|false|none (None: the mode's default)
    optional_booleans = sorted(f.name for f in fields(CellOptions)
                               if str(f.type) == "bool | None")
    numbers = sorted(f.name for f in fields(CellOptions) if str(f.type) == "float | None")
    sleep_fields = sorted(f.name for f in fields(SleepConfig) if str(f.type) == "float")

    def expected(item: str) -> ValueError:
        return ValueError(f"--set expects FIELD=true|false with FIELD one of {booleans}, "
                          f"FIELD=true|false|none with FIELD one of {optional_booleans}, "
                          f"FIELD=NUMBER|none with FIELD one of {numbers}, or "
                          f"sleep.FIELD=NUMBER with FIELD one of {sleep_fields}, or "
                          f"sleep.wake=RULE with RULE one of {WAKE_RULES}; got {item!r}")

    out: dict = {}
    for item in items:
        name, _, value = item.partition("=")
        if name in booleans and value.lower() in ("true", "false"):
            out[name] = value.lower() == "true"
        elif name in optional_booleans and value.lower() in ("true", "false", "none"):
            out[name] = None if value.lower() == "none" else value.lower() == "true"
        elif name in numbers:
            try:
                number = None if value.lower() == "none" else float(value)
            except ValueError:
                raise expected(item) from None
            try:
                CellOptions(**{name: number}).validate()
            except CellOptionsError as error:
                raise ValueError(f"--set {item!r}: {error}") from None
            out[name] = number
        elif name == "sleep.wake" and value in WAKE_RULES:
            out["sleep"] = replace(out.get("sleep", SleepConfig()), wake=value)
        elif name.startswith("sleep.") and name[6:] in sleep_fields:
            try:
                out["sleep"] = replace(out.get("sleep", SleepConfig()),
                                       **{name[6:]: float(value)})
            except ValueError:
                raise expected(item) from None
        else:
            raise expected(item)
    return out
