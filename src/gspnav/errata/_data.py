"""The errata's data file ``register.toml`` (package data), read once with :mod:`tomllib`, and
the template syntax of its prose: ``{name}`` a computed placeholder, ``{=text}`` a marked literal."""

import re
import tomllib
from importlib import resources
from types import MappingProxyType

#: The parsed ``register.toml`` (categories, kinds, texts, comparison notes, groups, items).
REGISTER = MappingProxyType(tomllib.loads(
    resources.files("gspnav.errata").joinpath("register.toml").read_text(encoding="utf-8")))
#: Notes of :func:`gspnav.errata.text_comparisons`, label -> template.
COMPARISON_NOTES = MappingProxyType(dict(REGISTER["comparison_notes"]))
#: ``{name}`` (group 1 None) or ``{=literal}`` (group 1 "=").
MARK = re.compile(r"\{(=)?((?(1)[^{}]*|[a-z][A-Za-z0-9_]*))\}")


def placeholders(text):
    """The placeholder names (``{name}``) in a template, in order."""
    return [m.group(2) for m in MARK.finditer(text) if not m.group(1)]


def fill(text, values):
    """A template with its placeholders replaced from ``values`` and its literals unmarked."""
    def one(m):
        if m.group(1):
            return m.group(2)
        if m.group(2) not in values:
            raise ValueError(f"values: no value for placeholder {{{m.group(2)}}}")
        return values[m.group(2)]
    return MARK.sub(one, text)
