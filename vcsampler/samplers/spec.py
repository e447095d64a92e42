"""One spelling of a sampler for every verb: ``name[:key=value,...]``, or a JSON object.

``vcsampler render --sampler``, ``vcsampler eval --samplers`` and ``vcsampler check --sampler`` (and the
harness's sampler entries) all read samplers through this module:

* ``independent``, ``vcsampler:pattern=net,mask_size=64`` -- a plugin name, optionally followed by
  ``:`` and comma-separated ``key=value`` options.  Values are read as an integer, else a float, else
  ``true`` / ``false``, else kept as a string.
* ``{"type": "vcsampler", "pattern": "net"}`` -- a JSON object with the plugin name under ``type``.

A list of samplers separates entries by commas or spaces (an option after a comma stays with the
entry before it: ``independent,vcsampler:pattern=net,mask_size=64,zsobol`` is three entries), or is a
JSON array of objects.  ``sample_count`` is never part of a spec: every verb sets it (``--spp``).

:func:`parse_sampler` reads one spec into ``(name, options)``, :func:`parse_samplers` a list into
canonical spec strings (:func:`format_sampler`), :func:`sampler_dict` gives the Mitsuba plugin dict.
"""
from __future__ import annotations

import json
import re

__all__ = ["format_sampler", "parse_sampler", "parse_samplers", "sampler_dict"]

_NAME = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*$")
#: what a spec looks like (the tail of every message about a malformed one)
GRAMMAR = "'name', 'name:key=value,...' or a JSON object such as '{\"type\": \"name\", \"key\": value}'"


def _value(text: str):
    t = text.strip()
    for conv in (int, float):
        try:
            return conv(t)
        except ValueError:
            pass
    if t.lower() in ("true", "false"):
        return t.lower() == "true"
    return t


def _check_options(spec, name: str, opts: dict) -> dict:
    if not isinstance(name, str) or not _NAME.match(name):
        raise ValueError(f"sampler {spec!r}: {name!r} is not a plugin name (expected {GRAMMAR})")
    for key, val in opts.items():
        if not isinstance(key, str) or not _NAME.match(key):
            raise ValueError(f"sampler {spec!r}: {key!r} is not a property name")
        if key in ("type", "sample_count"):
            raise ValueError(f"sampler {spec!r}: {key} is not an option (the sample count is set with --spp)")
        if isinstance(val, str) and ("," in val or not val.strip()):
            raise ValueError(f"sampler {spec!r}: option {key}={val!r} must be non-empty and have no comma")
        if not isinstance(val, (bool, int, float, str)):
            raise ValueError(f"sampler {spec!r}: option {key} must be a number, a boolean or a string, "
                             f"got {val!r}")
    return opts


def _from_json(spec: str, obj) -> tuple[str, dict]:
    if not isinstance(obj, dict) or "type" not in obj:
        raise ValueError(f"sampler {spec!r}: a JSON sampler must be an object with a 'type'")
    opts = {k: v for k, v in obj.items() if k != "type"}
    return obj["type"], _check_options(spec, obj["type"], opts)


def parse_sampler(spec) -> tuple[str, dict]:
    """``"name:k=v,k2=v2"`` or ``'{"type": "name", "k": v}'`` (or that dict) -> ``("name", {"k": v, ...})``.

    Raises ``ValueError`` naming the spec for a malformed one.
    """
    if isinstance(spec, dict):
        return _from_json(spec, spec)
    if not isinstance(spec, str) or not spec.strip():
        raise ValueError(f"sampler must be a non-empty string {GRAMMAR}, got {spec!r}")
    text = spec.strip()
    if text.startswith("{"):
        try:
            obj = json.loads(text)
        except json.JSONDecodeError as exc:
            raise ValueError(f"sampler {spec!r}: invalid JSON ({exc})") from None
        return _from_json(spec, obj)
    name, _, rest = text.partition(":")
    opts = {}
    if rest:
        for item in rest.split(","):
            key, eq, val = item.partition("=")
            if not eq or not val.strip():
                raise ValueError(f"sampler {spec!r}: option {item!r} is not key=value")
            opts[key.strip()] = _value(val)
    return name.strip(), _check_options(spec, name.strip(), opts)


def _text(value) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    return repr(value) if isinstance(value, float) else str(value)


def format_sampler(name: str, opts: dict | None = None) -> str:
    """The canonical spec string of ``(name, opts)``: ``name`` or ``name:key=value,...`` (options in order)."""
    opts = _check_options(name, name, dict(opts or {}))
    return name if not opts else name + ":" + ",".join(f"{k}={_text(v)}" for k, v in opts.items())


def parse_samplers(text: str) -> list[str]:
    """The canonical spec strings of a list of samplers (see the module docstring); ``ValueError`` if empty."""
    if not isinstance(text, str) or not text.strip():
        raise ValueError(f"give at least one sampler ({GRAMMAR})")
    text = text.strip()
    if text[0] in "[{":
        try:
            obj = json.loads(text)
        except json.JSONDecodeError as exc:
            raise ValueError(f"samplers {text!r}: invalid JSON ({exc})") from None
        items = obj if isinstance(obj, list) else [obj]
        if not items:
            raise ValueError(f"give at least one sampler ({GRAMMAR})")
        return [format_sampler(*_from_json(text, o)) for o in items]
    out: list[str] = []
    for tok in text.split():
        for part in tok.split(","):
            if not part:
                continue
            # "k=v" after a comma continues the entry before it when that one has options
            if "=" in part and ":" not in part and out and ":" in out[-1]:
                out[-1] += "," + part
            else:
                out.append(part)
    return [format_sampler(*parse_sampler(s)) for s in out]


def sampler_dict(spec, spp: int, **extra) -> dict:
    """The Mitsuba plugin dict of ``spec`` at ``spp`` samples per pixel (``extra``: more properties)."""
    name, opts = parse_sampler(spec)
    return {"type": name, "sample_count": int(spp), **opts, **extra}
