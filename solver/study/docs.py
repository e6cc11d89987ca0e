"""Generated documentation: the key tables of docs/configuration.md and config/README.md, from
solver.config.PARAMETERS and the study schema (``workflow/scripts/make_schema.py`` writes them;
a test fails when they drift)."""

from __future__ import annotations

from typing import Mapping

from .schema import _parameters, config_schema


def _cell(value) -> str:
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(f"{v:g}" if isinstance(v, float) else str(v) for v in value) + "]"
    if value is None:
        return "null"
    return str(value).replace("|", "\\|")


def case_parameter_table(parameters: Mapping | None = None) -> str:
    """Markdown table of every case parameter (docs/configuration.md), from PARAMETERS."""
    params = dict(parameters if parameters is not None else _parameters())
    rows = ["| key | group | default | unit | allowed | description |", "|---|---|---|---|---|---|"]
    for name, p in params.items():
        rows.append(f"| `{name}` | {p.group} | {_cell(p.default)} | {p.unit} | {p.range_text()} | "
                    f"{_cell(p.description)} |")
    return "\n".join(rows)


def study_key_table(schema: Mapping | None = None) -> str:
    """Markdown table of the study config's own keys (config/README.md), from the schema: every
    key outside ``case``/``sweep`` with its default, unit and description."""
    schema = schema if schema is not None else config_schema()
    rows = ["| key | default | unit | description |", "|---|---|---|---|"]

    def walk(props, prefix):
        for key, sub in props.items():
            if prefix == "" and key in ("case", "sweep"):
                continue
            if prefix == "validation." and key == "case":
                continue
            name = prefix + key
            if sub.get("type") == "object" and "properties" in sub:
                walk(sub["properties"], name + ".")
                continue
            rows.append(f"| `{name}` | {_cell(sub.get('default'))} | {sub.get('unit', '-')} | "
                        f"{_cell(sub.get('description', ''))} |")

    walk(schema["properties"], "")
    return "\n".join(rows)


def replace_block(text: str, name: str, content: str) -> str:
    """Replace the text between ``<!-- name:begin -->`` and ``<!-- name:end -->`` markers."""
    begin, end = f"<!-- {name}:begin -->", f"<!-- {name}:end -->"
    i, j = text.find(begin), text.find(end)
    if i < 0 or j < i:
        raise ValueError(f"markers {begin} ... {end} not found")
    return text[: i + len(begin)] + "\n" + content.strip() + "\n" + text[j:]
