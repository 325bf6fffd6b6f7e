"""The README's benchmark table is written from bench.json, between its markers, and nothing else moves."""
import json

import pytest

from bench.__main__ import BEGIN, END, main
from bench.record import BenchFile


def bench_json(path):
    b = BenchFile(path)
    b.add("codec decode per frame", 0.74, "us", baseline=2.73, baseline_name="cantools")
    b.add("campaign runs per second", 3.5, "1/s", note="2 workers")
    b.write()
    return path


def test_the_table_has_each_figure_its_baseline_and_ratio(tmp_path):
    text = BenchFile.load(bench_json(tmp_path / "bench.json")).markdown().splitlines()
    assert text[0] == "| figure | value | baseline (same run) | ratio |"
    assert text[2] == "| codec decode per frame | 0.74 us | cantools: 2.73 us | 0.271 |"
    assert text[3] == "| campaign runs per second (2 workers) | 3.5 1/s |  |  |"


def test_from_json_rewrites_only_between_the_markers(tmp_path, capsys):
    readme = tmp_path / "README.md"
    readme.write_text(f"# title\n\nprose before\n{BEGIN}\nold table\n{END}\nprose after\n")
    assert main(["--out", str(bench_json(tmp_path / "bench.json")), "--from-json", "--readme", str(readme)]) == 0
    head, rest = readme.read_text().split(BEGIN)
    body, tail = rest.split(END)
    assert head == "# title\n\nprose before\n" and tail == "\nprose after\n"
    assert "old table" not in body and "| codec decode per frame | 0.74 us |" in body
    assert json.loads((tmp_path / "bench.json").read_text())["entries"][0]["ratio"] == pytest.approx(0.74 / 2.73)


@pytest.mark.parametrize("case", ["no markers", "no json"])
def test_a_readme_without_markers_or_a_missing_json_is_refused_before_anything_runs(tmp_path, capsys, case):
    readme = tmp_path / "README.md"
    readme.write_text("no markers here\n" if case == "no markers" else f"{BEGIN}\n{END}\n")
    with pytest.raises(SystemExit) as e:
        main(["--out", str(tmp_path / "absent.json"), "--from-json", "--readme", str(readme)])
    assert e.value.code == 2
    err = capsys.readouterr().err.strip().splitlines()[-1]
    assert ("markers" if case == "no markers" else "absent.json does not exist") in err


def test_the_results_tables_refuse_a_readme_without_markers_before_running(tmp_path, capsys):
    from hil.tables import main as tables_main
    readme = tmp_path / "README.md"
    readme.write_text("no markers here\n")
    with pytest.raises(SystemExit) as e:
        tables_main(["--readme", str(readme), "--out", str(tmp_path / "runs")])
    assert e.value.code == 2 and not (tmp_path / "runs").exists()
    assert "no <!-- results:begin --> ... <!-- results:end --> markers" in capsys.readouterr().err
