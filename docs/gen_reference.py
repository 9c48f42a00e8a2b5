"""Write the documentation site's generated reference pages from the code.

``python docs/gen_reference.py`` (``make docs`` runs it) rewrites ``docs/reference/*.md``
from the config schema (every key, unit, default, description) and the row schema
(every output column, its type, unit and label; every history column and its unit). ``--check`` writes nothing and exits 1 when a committed page is stale;
the test suite runs that, so a page can never drift from the code.
"""

from __future__ import annotations

import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent))  # the package of this checkout, whatever is installed


def _cell(value: object) -> str:
    text = "" if value is None else str(value)
    return text.replace("|", "\\|").replace("\n", " ")


def config_keys_page() -> str:
    from rfbi_cli.config import config_keys

    lines = [
        "# Config keys",
        "",
        "Generated from the config schema by `docs/gen_reference.py`; do not edit by hand.",
        "Each key is a dotted name for a config file or `--set KEY=VALUE` (list items by",
        "index, e.g. `machine.bearings.0.clearance`). `rfbi keys` prints the same table.",
        "Every number is finite; *accepted* is its range (in the key's unit), physically generous",
        "bounds that refuse a typo of several orders of magnitude with the range in the message.",
        "",
        "| key | unit | default | accepted | meaning |",
        "|---|---|---|---|---|",
    ]
    for k in config_keys():
        lines.append(f"| `{_cell(k['key'])}` | {_cell(k['unit'])} | {_cell(k['default'])} | {_cell(k['accepted'])} "
                     f"| {_cell(k['description'])} |")
    return "\n".join(lines) + "\n"


def output_columns_page() -> str:
    from rfbi_cli.outputs import KEY_COLUMNS, OUTPUT_COLUMNS, RECORD_COLUMNS

    lines = [
        "# Output columns",
        "",
        "Generated from the row schema (`rfbi_cli/outputs.py`) by `docs/gen_reference.py`; do",
        "not edit by hand. A results table (`rfbi sweep`) has the key columns, then one column",
        "per swept parameter (named by its config key, unit as in [config keys](config-keys.md)),",
        "then the outputs; `rfbi run --out` writes the outputs per configuration. The unit,",
        "label and role of each column are also in the Arrow field metadata of every part.",
        "A study with a suite (`suite:`, see [ground motions](../ground-motions.md)) has the",
        "record columns (role `record`) after the keys.",
        "",
        "| column | type | unit | meaning | role |",
        "|---|---|---|---|---|",
    ]
    for c in KEY_COLUMNS + RECORD_COLUMNS + OUTPUT_COLUMNS:
        lines.append(f"| `{_cell(c.name)}` | {_cell(c.dtype)} | {_cell(c.unit)} | {_cell(c.label)} | {_cell(c.role)} |")
    from rfbi_cli.outputs import DEFAULT_EQUIPMENT, equipment_columns
    from rfbi_cli.study.spectra_table import FIELDS, SPECTRA_DIR

    d, b = DEFAULT_EQUIPMENT
    lines += [
        "",
        "## Per disk and per bearing",
        "",
        f"The table above has the columns of the default machine ({d} disk, {b} bearings). The",
        "per-disk and per-bearing columns are numbered from 1 in the order of `machine.disks` and",
        "`machine.bearings`, for any number: a table has them for the most disks and bearings",
        "any of its cases has (empty where a case has fewer, NaN for a rigid machine):",
        "",
        "| column | type | unit | meaning |",
        "|---|---|---|---|",
    ]
    for c in equipment_columns(1, 1):
        name = c.name.replace("disk1", "disk{K}").replace("bearing1", "bearing{K}")
        lines.append(f"| `{_cell(name)}` | {_cell(c.dtype)} | {_cell(c.unit)} | {_cell(c.label.replace(' 1', ' K'))} |")
    lines += [
        "",
        "`peak_disk_acc_*` is the heaviest disk's (the first of the heaviest); `peak_journal_ratio`",
        "the largest of the bearings' `peak_bearing{K}_journal_ratio`.",
        "",
        "## Floor spectra table",
        "",
        f"A study with `spectra:` also writes `{SPECTRA_DIR}/` in its results directory (docs/ground-motions.md):",
        "one row per run, location, damping ratio and period.",
        "",
        "| column | type | unit |",
        "|---|---|---|",
    ]
    for name, dtype, unit in FIELDS:
        lines.append(f"| `{name}` | {dtype} | {unit} |")
    return "\n".join(lines + [""] + history_columns_section()) + "\n"


def history_columns_section() -> list[str]:
    from rfbi_cli.model.system import ISOLATOR_NAMES
    from rfbi_cli.outputs import HISTORY_COLUMNS

    lines = [
        "## History columns",
        "",
        "A history table (`rfbi run --history FILE`, a study's `histories: true`) has one row per",
        "configuration and output time, one column per output channel of the solver, named with",
        "its unit. `{iso}` is an isolator site (" + ", ".join(f"`{i}`" for i in ISOLATOR_NAMES) + "),",
        "`{k}` a number from 1 (a floor, a storey, a disk, a bearing), `{c}` a direction (`x`, `y`).",
        "Renamed after 0.1.0, so that the name carries the unit: history tables written up to 0.1.0",
        "named each column by its channel alone (`disk_acc`, `slip_machine`), and disks and bearings",
        "were numbered from 0 (the solver's channels still are) until they were spelled as their peak",
        "columns are (`disk{k}_acc_m_s2`, `peak_disk{k}_acc_m_s2`); `rfbi plot-history` and the",
        "report read those too (`rfbi_cli.outputs.history_renamed`: an old name is never a new one).",
        "",
        "| column | unit | meaning | channel (the name up to 0.1.0) | the name numbered from 0 |",
        "|---|---|---|---|---|",
    ]
    for h in HISTORY_COLUMNS:
        legacy = f"`{_cell(h.legacy)}`" if h.legacy else ""
        lines.append(f"| `{_cell(h.column)}` | {_cell(h.unit)} | {_cell(h.label)} | `{_cell(h.channel)}` | {legacy} |")
    return lines


def pages() -> dict[str, str]:
    return {"config-keys.md": config_keys_page(), "output-columns.md": output_columns_page()}


def main(argv: list[str]) -> int:
    check = "--check" in argv
    out = HERE / "reference"
    stale = []
    for name, text in pages().items():
        path = out / name
        if check:
            if not path.exists() or path.read_text() != text:
                stale.append(str(path))
        else:
            out.mkdir(exist_ok=True)
            path.write_text(text)
    if stale:
        print("stale generated pages (run `make docs`): " + ", ".join(stale), file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
