"""The HTML page of a result directory (see :mod:`deorbit.report`)."""

from __future__ import annotations

import base64
import contextlib
import datetime as _dt
import html
import math
import os
from pathlib import Path
from typing import Any

from deorbit._input import read_bounded_bytes, read_json_object
from deorbit.errors import InputError

IMAGE_TYPES = {".png": "image/png", ".svg": "image/svg+xml", ".jpg": "image/jpeg", ".jpeg": "image/jpeg"}
SCENARIO_NAMES = ("scenario.toml", "inputs.toml")
MANIFEST = "manifest.json"
SUMMARY = "summary.json"
MAX_LIST_SHOWN = 8
"""A list in the summary with at most this many scalar items is shown in full; a longer one by its size."""
SIGNIFICANT_DIGITS = 6
MAX_FILES = 10_000
"""The most files a report lists (a result directory holds tens; a campaign's, a file per chunk)."""
MAX_IMAGE_BYTES = 64 * 1024 * 1024
"""The most plot bytes a page embeds (a result's plots are a few MB)."""
_CSP = (
    '<meta http-equiv="Content-Security-Policy" content="default-src \'none\'; img-src data:; '
    "style-src 'unsafe-inline'\">"
)

_CSS = """
body{font-family:system-ui,-apple-system,"Segoe UI",Helvetica,Arial,sans-serif;margin:2em auto;max-width:72em;
padding:0 1em;color:#1b1f24;line-height:1.4}
h1{font-size:1.6em;margin-bottom:.2em}h2{font-size:1.2em;border-bottom:1px solid #d0d7de;padding-bottom:.2em;
margin-top:1.8em}
table{border-collapse:collapse;font-size:.92em}td,th{border:1px solid #d0d7de;padding:.25em .6em;text-align:left;
vertical-align:top}th{background:#f6f8fa}td.num{text-align:right;font-variant-numeric:tabular-nums;white-space:nowrap}
.ok{color:#116329;font-weight:600}.fail{color:#a40e26;font-weight:600}.meta{color:#57606a;font-size:.9em}
figure{margin:1em 0}figure img{max-width:100%;border:1px solid #d0d7de}figcaption{color:#57606a;font-size:.9em}
pre{background:#f6f8fa;padding:.8em;overflow-x:auto;font-size:.85em}
.wide{overflow-x:auto;max-width:100%}.wide table{font-size:.85em}
"""


def display_number(value: float) -> str:
    """How the page shows a number of the summary: integers in full, floats to 6 significant digits."""
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, int):
        return str(value)
    if not math.isfinite(value):
        return str(value)
    return f"{value:.{SIGNIFICANT_DIGITS}g}"


def _scalar_text(value: Any) -> str:
    if value is None:
        return "—"
    if isinstance(value, bool | int | float):
        return display_number(value)
    return str(value)


def _is_scalar(value: Any) -> bool:
    return value is None or isinstance(value, bool | int | float | str)


def headline_rows(summary: dict[str, Any]) -> list[tuple[str, str]]:
    """The (name, shown value) rows of the headline table: every scalar of the summary, the scalars of a
    nested section as ``section.name``, short lists of scalars in full (longer ones by their length). The
    rule list has its own table."""
    rows: list[tuple[str, str]] = []

    def add(name: str, value: Any, depth: int) -> None:
        if _is_scalar(value):
            rows.append((name, _scalar_text(value)))
        elif isinstance(value, dict) and depth < 2:
            for k, v in value.items():
                add(f"{name}.{k}", v, depth + 1)
        elif isinstance(value, list | tuple):
            if all(_is_scalar(v) for v in value) and len(value) <= MAX_LIST_SHOWN:
                rows.append((name, ", ".join(_scalar_text(v) for v in value)))
            else:
                rows.append((name, f"({len(value)} values)"))

    for key, value in summary.items():
        if key != "rules" and key not in _stat_sections(summary):
            add(str(key), value, 0)
    return rows


def _stat_sections(summary: dict[str, Any]) -> dict[str, dict[str, dict[str, Any]]]:
    """The sections of the summary that are tables of statistics (a campaign's ``metrics``, ``inputs``): a
    dict of at least two entries, each a dict of scalars; shown as one table each (a row per entry, a column
    per statistic), not as hundreds of ``section.entry.statistic`` rows."""
    out = {}
    for key, value in summary.items():
        if (isinstance(value, dict) and len(value) >= 2
                and all(isinstance(v, dict) and v and all(_is_scalar(x) for x in v.values()) for v in value.values())):
            out[str(key)] = value
    return out


def _stat_table(section: dict[str, dict[str, Any]]) -> str:
    cols: list[str] = []
    for entry in section.values():
        cols += [c for c in entry if c not in cols]
    head = "<tr><th></th>" + "".join(f"<th>{html.escape(c)}</th>" for c in cols) + "</tr>"
    body = []
    for name, entry in section.items():
        cells = []
        for c in cols:
            v = entry.get(c)
            cls = ' class="num"' if isinstance(v, int | float) and not isinstance(v, bool) else ""
            cells.append(f"<td{cls}>{html.escape(_scalar_text(v)) if c in entry else ''}</td>")
        body.append(f"<tr><th>{html.escape(name)}</th>{''.join(cells)}</tr>")
    return f'<div class="wide"><table>{head}{"".join(body)}</table></div>'


def _table(rows: list[tuple[str, str]]) -> str:
    body = "".join(
        f"<tr><th>{html.escape(k)}</th><td>{html.escape(v)}</td></tr>" for k, v in rows
    )
    return f"<table>{body}</table>"


def _rule_table(rules: list[dict[str, Any]]) -> str:
    cols = ("name", "limit_years", "probability", "required_probability", "compliant", "margin_days")
    head = "".join(f"<th>{c}</th>" for c in cols)
    body = []
    for rule in rules:
        cells = []
        for c in cols:
            v = rule.get(c)
            if c == "compliant" and isinstance(v, bool):  # (anything else is shown as it is)
                cls = "ok" if v else "fail"
                cells.append(f'<td class="{cls}">{"COMPLIANT" if v else "NOT COMPLIANT"}</td>')
            else:
                cls = ' class="num"' if isinstance(v, int | float) and not isinstance(v, bool) else ""
                cells.append(f"<td{cls}>{html.escape(_scalar_text(v))}</td>")
        body.append("<tr>" + "".join(cells) + "</tr>")
    return f"<table><tr>{head}</tr>{''.join(body)}</table>"


def _files(directory: Path) -> tuple[list[Path], bool]:
    """The regular files under the directory (hidden ones left out), in name order: at most MAX_FILES; and
    whether there were more."""
    found: list[Path] = []
    for p in directory.rglob("*"):
        if p.is_file() and not p.name.startswith("."):
            if len(found) == MAX_FILES:
                return sorted(found), True
            found.append(p)
    return sorted(found), False


def _images(directory: Path, files: list[Path]) -> tuple[list[tuple[str, str]], list[str]]:
    """(relative name, data URI) of the images among ``files``, in name order, up to MAX_IMAGE_BYTES in all;
    and the names of those left out beyond it."""
    out, left = [], []
    total = 0
    for p in files:
        if p.suffix.lower() in IMAGE_TYPES:
            rel = str(p.relative_to(directory))
            size = p.stat().st_size
            if total + size > MAX_IMAGE_BYTES:
                left.append(rel)
                continue
            raw = read_bounded_bytes(p, "plot", MAX_IMAGE_BYTES - total)
            total += len(raw)
            out.append((rel, f"data:{IMAGE_TYPES[p.suffix.lower()]};base64,{base64.b64encode(raw).decode('ascii')}"))
    return out, left


def _text_of(path: Path, what: str) -> str:
    """A text file shown in the report (size bounded; bytes that are not UTF-8 shown as U+FFFD)."""
    return read_bounded_bytes(path, what).decode("utf-8", errors="replace")


def _load_summary(directory: Path) -> tuple[dict[str, Any], list[tuple[str, str]]]:
    """The summary of a result directory and the scenario texts (title, text) it keeps."""
    scenarios: list[tuple[str, str]] = []
    for name in SCENARIO_NAMES:
        if (directory / name).is_file():
            scenarios.append((name, _text_of(directory / name, "scenario file")))
    summary_path = directory / SUMMARY
    if os.path.lexists(summary_path):
        return read_json_object(summary_path, "summary"), scenarios
    if os.path.lexists(directory / MANIFEST):  # a campaign directory
        from deorbit.campaign import summarize
        from deorbit.campaign.store import read_manifest

        manifest = read_manifest(directory)
        for key, title in (("campaign_text", "campaign"), ("base_text", "base scenario")):
            if isinstance(manifest.get(key), str):
                scenarios.append((title, manifest[key]))
        summary = dict(summarize(str(directory)))
        summary["kind"] = f"campaign ({summary.get('kind') or manifest.get('kind', '?')})"
        return summary, scenarios
    raise InputError(
        f"invalid DIR {str(directory)!r}: no {SUMMARY} (a run's result) or {MANIFEST} (a campaign) there"
    )


def build_report(directory: str | Path, scenario_file: str | Path | None = None,
                 label: str | None = None) -> tuple[str, dict[str, Any]]:
    """The HTML text of the report of ``directory`` and the summary it shows (``label``: the directory's
    name to show, default its path; a job writing into a staged directory gives the final one)."""
    from deorbit import __version__

    d = Path(directory)
    if not d.is_dir():
        raise InputError(f"invalid DIR {str(d)!r}: not a directory")
    summary, scenarios = _load_summary(d)
    if scenario_file is not None:
        p = Path(scenario_file)
        if not p.exists():
            raise InputError(f"invalid --scenario {str(p)!r}: no such file")
        scenarios.insert(0, (p.name, _text_of(p, "--scenario file")))
    kind = str(summary.get("kind", "result"))
    name = str(summary.get("name") or summary.get("scenario") or summary.get("object_name") or d.name)
    created = _dt.datetime.now(_dt.UTC).strftime("%Y-%m-%dT%H:%M:%SZ")
    src = html.escape(label if label is not None else str(d.resolve()))
    parts = [
        "<!DOCTYPE html><html lang=\"en\"><head><meta charset=\"utf-8\">",
        _CSP,
        f"<title>deorbit {html.escape(kind)}: {html.escape(name)}</title><style>{_CSS}</style></head><body>",
        f"<h1>{html.escape(kind)}: {html.escape(name)}</h1>",
        f'<p class="meta">deorbit {html.escape(__version__)} · report made {created} · from {src}</p>',
    ]
    rules = summary.get("rules")
    if isinstance(rules, list) and rules and all(isinstance(r, dict) for r in rules):
        parts += ["<h2>Rules</h2>", _rule_table(rules)]
    parts += ["<h2>Headline figures</h2>", _table(headline_rows(summary))]
    for key, section in _stat_sections(summary).items():
        parts += [f"<h2>{html.escape(key)}</h2>", _stat_table(section)]
    files, more = _files(d)
    images, left_out = _images(d, files)
    parts.append("<h2>Plots</h2>")
    if not images and not left_out:
        parts.append("<p>This directory holds no plot.</p>")
    for rel, uri in images:
        alt = html.escape(rel)
        parts.append(f'<figure><img src="{uri}" alt="{alt}"><figcaption>{alt}</figcaption></figure>')
    if left_out:
        parts.append(
            f"<p>Not shown (the page holds at most {MAX_IMAGE_BYTES // (1024 * 1024)} MiB of plots): "
            + ", ".join(html.escape(x) for x in left_out)
            + "</p>"
        )
    parts.append("<h2>Scenario</h2>")
    if not scenarios:
        parts.append(
            f"<p>The directory keeps no scenario file; the run names it <code>{html.escape(name)}</code> "
            "(give it with <code>--scenario FILE</code> to show it here).</p>"
        )
    for title, text in scenarios:
        parts.append(f"<h3>{html.escape(title)}</h3><pre>{html.escape(text)}</pre>")
    parts.append("<h2>Files</h2><table><tr><th>file</th><th>bytes</th></tr>")
    parts += [
        f'<tr><td>{html.escape(str(p.relative_to(d)))}</td><td class="num">{p.stat().st_size}</td></tr>'
        for p in files
    ]
    if more:
        parts.append(f'<tr><td colspan="2">(the first {MAX_FILES} files only)</td></tr>')
    parts.append(f'</table><p class="meta">software: deorbit {html.escape(__version__)}</p></body></html>\n')
    return "".join(parts), summary


def write_report(directory: str | Path, out: str | Path | None = None,
                 scenario_file: str | Path | None = None, label: str | None = None) -> Path:
    """Writes the report of ``directory`` (atomically) to ``out`` (default ``DIR/report.html``)."""
    from deorbit._io import atomic_path, check_output_file

    target = check_output_file(Path(out) if out is not None else Path(directory) / "report.html", "-o/--out")
    inputs = [Path(directory) / n for n in (SUMMARY, MANIFEST, *SCENARIO_NAMES)]
    if scenario_file is not None:
        inputs.append(Path(scenario_file))
    for p in inputs:
        with contextlib.suppress(OSError):
            if p.is_file() and target.exists() and os.path.samefile(p, target):
                raise InputError(f"invalid -o/--out: {target} is the report's own input {p}; give another file")
    text, _ = build_report(directory, scenario_file, label)
    with atomic_path(target) as tmp:
        tmp.write_text(text, encoding="utf-8")
    return target
