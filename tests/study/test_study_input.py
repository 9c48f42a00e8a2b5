"""Study files: duplicates, emptiness, size, records parsed up front; the fast per-case
validation equals the whole one, and the unit ids are :func:`unit_id`'s."""

from __future__ import annotations

from pathlib import Path

import pytest

from rfbi_cli.errors import InputError
from rfbi_cli.study.ids import UnitIds, effective_config, unit_id
from rfbi_cli.study.spec import load_study
from rfbi_cli.study.sweep import plan, record_checksums

from ..conftest import assert_input_error, write_study


@pytest.mark.parametrize("text,key,line,needle", [
    ("sweep:\n  grid:\n    - building.period: [0.2, 0.5]\n    - building.period: [1.0]\n",
     "sweep.grid.1", 4, "'building.period' is swept twice (also in entry 0)"),
    ("sweep:\n  zip:\n    - {building.period: [0.2, 0.5]}\n    - {building.period: [0.3, 0.4]}\n",
     "sweep.zip.1", 4, "swept twice"),
    ("sweep:\n  cases:\n    - {building.period: 0.2}\n    - {building.period: 0.2}\n",
     "sweep.cases.1", 4, "duplicate case (the same as case 0)"),
    ("sweep:\n  building.period: [0.2, 0.3, 0.2]\n", "sweep.building.period.2", 2, "duplicate value 0.2"),
    ("configurations: [fixed, fixed]\n", "configurations.1", 1, "duplicate configuration 'fixed'"),
    ("sweep:\n  grid:\n    - cases: [{building.period: 0.2}, {building.period: 0.3}]\n"
     "    - cases: [{isolators.machine.mu: 0.1}]\n  \n", None, None, None),
    ("max_cases: 3\nsweep:\n  building.period: [0.2, 0.3, 0.4, 0.5]\n", "max_cases", 1,
     "expands to 4 cases, more than max_cases (3)"),
    ("set:\n  machine.bearings.1.node: 0\n", "machine.bearings.1.node", 2, "one bearing per node"),
])
def test_duplicates_and_limits_name_file_key_and_line(tmp_path, cli, text, key, line, needle):
    f = write_study(tmp_path, text)
    if needle is None:  # a valid nesting: no duplicate
        assert len(load_study(f).cases) == 2
        return
    with pytest.raises(InputError) as exc:
        load_study(f)
    msg = str(exc.value)
    assert msg.startswith(f"{f}:{line}: {key}: "), msg
    assert needle in msg, msg


def test_cases_equal_after_expansion_are_refused(tmp_path):
    ok = write_study(tmp_path, "sweep:\n  zip:\n    building.period: [0.2, 0.2]\n    isolators.machine.mu: [0.1, 0.2]\n")
    assert len(load_study(ok).cases) == 2  # a value repeated in a zip is no duplicate case
    f = write_study(tmp_path, "sweep:\n  zip:\n    building.period: [0.2, 0.2]\n    isolators.machine.mu: [0.1, 0.1]\n",
                    "twice.yaml")
    with pytest.raises(InputError, match=r"twice.yaml:1: sweep: cases 0 and 1 are the same"):
        load_study(f)


def test_an_empty_study_is_an_error(tmp_path, cli):
    f = write_study(tmp_path, "")
    assert_input_error(cli("validate", str(f)), str(f), "empty study file")
    g = write_study(tmp_path, "# nothing\n", "comments.yaml")
    assert_input_error(cli("validate", str(g)), "empty study file")


def test_a_large_study_asks_for_yes_or_max_cases(tmp_path, cli):
    big = "sweep:\n  grid:\n    building.period: {start: 0.1, stop: 10, num: 1000}\n" \
          "    machine.speed_rpm: {start: 500, stop: 3000, num: 1000}\n"
    f = write_study(tmp_path, big)
    err = assert_input_error(cli("validate", str(f)), f"{f}:1: sweep:", "1,000,000 cases", "--yes", "max_cases")
    assert "max_cases: 1000000" in err
    n = load_study(write_study(tmp_path, "max_cases: 120000\n" + big.replace("num: 1000}\n", "num: 110}\n"),
                               "ok.yaml"))
    assert len(n.cases) == 110 * 110


def test_fast_case_configs_equal_whole_validation(tmp_path):
    f = write_study(tmp_path, """\
set:
  machine.shaft.n_elements: 10
sweep:
  grid:
    - machine.bearings.1.node: [-1, 9]
    - building.period: [0.2, 1.5]
    - machine.bearings: [[{type: linear, node: 0, kxx: 1.0e8, kyy: 1.0e8}, {type: fluid_film, node: -1}]]
    - isolators.machine.mu: [0, 0.25]
""")
    st = load_study(f)
    assert len(st.cases) == 8
    for case, cfg in zip(st.cases, st.configs):
        whole = st.case_config(case)  # no base: the whole validation
        assert cfg.model_dump() == whole.model_dump()
        assert cfg.locate("building", "period") == whole.locate("building", "period")
        assert cfg.locate("machine", "shaft", "n_elements") == whole.locate("machine", "shaft", "n_elements")
    # sections no case overrides are shared (validated once), the overridden ones are not
    assert st.configs[0].excitation is st.configs[1].excitation
    assert st.configs[0].building is not st.configs[2].building


def test_a_bad_value_in_one_case_names_its_line(tmp_path):
    f = write_study(tmp_path, "sweep:\n  grid:\n    building.period: [0.2, 1e-300]\n")
    with pytest.raises(InputError) as exc:
        load_study(f)
    assert str(exc.value).startswith(f"{f}:3: building.period: expected a number in [0.0001, 100] s"), exc.value


def test_unit_ids_equal_unit_id(tmp_path):
    from rfbi_cli.config import load_config

    st = load_study(write_study(tmp_path, "sweep:\n  grid:\n    building.period: [0.2, 0.5]\n"
                                          "    isolators.machine.mu: [0.0, 0.1]\n    machine.speed_rpm: [880, 2300]\n"))
    cfgs = list(st.configs) + [
        load_config(sets=["machine.bearings.0={type: linear, kxx: 1.0e8, cxy: -3.5}"]),
        load_config(sets=["excitation.vertical=null", "machine.shaft.elements=[{length: 1, outer_diameter: 0.2}]",
                          "building.storey_height=3.5"]),
    ]
    ids = UnitIds()
    confs = list(st.spec.configurations)
    for cfg in cfgs:
        recs = record_checksums(cfg, Path(tmp_path))
        got = ids.ids(cfg, confs, recs)
        assert got == {c: unit_id(c, effective_config(cfg, c), recs) for c in confs}


@pytest.mark.parametrize("content", [b"\x00\x01garbage\xff" * 30, b"PEER\nx\nx\nNPTS=  100, DT= .0100 SEC\n0.1 0.2\n"])
def test_every_record_is_parsed_before_anything_runs(tmp_path, cli, content):
    (tmp_path / "bad.AT2").write_bytes(content)
    f = write_study(tmp_path, "set:\n  excitation.horizontal.record: bad.AT2\n  excitation.vertical: null\n"
                              "sweep:\n  building.period: [0.2, 0.3]\n")
    with pytest.raises(InputError) as exc:
        plan(load_study(f), tmp_path / "out")
    assert "bad.AT2" in str(exc.value)
    err = assert_input_error(cli("validate", str(f)), "bad.AT2")
    assert "\\x" not in err  # no raw bytes
    assert_input_error(cli("sweep", str(f), "--out", str(tmp_path / "out")), "bad.AT2")
    assert not (tmp_path / "out").exists()


def test_a_large_study_shows_its_validation_and_planning_as_they_go(tmp_path, capsys):
    from rfbi_cli.study.spec import PROGRESS_FROM

    side = int(PROGRESS_FROM ** 0.5) + 2  # a little over PROGRESS_FROM cases
    f = write_study(tmp_path, f"sweep:\n  grid:\n    building.period: {{start: 0.1, stop: 10, num: {side}}}\n"
                              f"    machine.speed_rpm: {{start: 500, stop: 3000, num: {side}}}\n")
    p = plan(load_study(f, progress=True), tmp_path / "out", progress=True)
    err = capsys.readouterr().err
    n = side * side
    assert p.n_rows == 4 * n
    assert "validating study" in err and "planning study" in err and f"/{n}" in err, err
    small = write_study(tmp_path, "sweep:\n  building.period: [0.2, 0.3]\n", "small.yaml")
    plan(load_study(small, progress=True), tmp_path / "out", progress=True)
    assert capsys.readouterr().err == ""  # a small study: no bar
