"""evolve show's text and the one table formatter behind evolve show, evolve bench and the
reproduction's report.md: exact strings from hand-made inputs."""

import json

from evolve.commands.summary import format_score, read_logbook, scenario_table, summary
from evolve.commands.tables import format_records, format_table


def test_text_table_right_aligns_under_an_underlined_header():
    text = format_table(["gen", "max"], [[1, 12.3456789], [10, None]])
    assert text.splitlines() == ["gen      max", "---  -------", "  1  12.3457", " 10         "]


def test_text_table_without_header_aligns_per_column():
    text = format_table(None, [("ratio", "0.619"), ("raw mj_step", "32,274")], align="lr")
    assert text.splitlines() == ["ratio         0.619", "raw mj_step  32,274"]


def test_markdown_table_formats_floats_and_escapes_bars():
    text = format_table(["name", "x"], [["|a|", 0.12345], ["b", 2857.54], ["c", 3]], markdown=True)
    assert text.splitlines() == [
        "| name | x |",
        "|---|---|",
        "| \\|a\\| | 0.123 |",
        "| b | 2857.5 |",
        "| c | 3 |",
    ]


def test_records_fill_missing_keys_with_empty_cells():
    assert format_records([{"a": 1}], ["a", "b"]).splitlines() == ["a  b", "-  -", "1   "]


def test_read_logbook_turns_cells_into_numbers(tmp_path):
    (tmp_path / "logbook.csv").write_text("gen,max,note,std\n1,2.5,x,\n")
    assert read_logbook(tmp_path / "logbook.csv") == [
        {"gen": 1, "max": 2.5, "note": "x", "std": None}
    ]


def test_format_score_leaves_out_missing_terms():
    assert format_score({"S_t": 1.5, "V1": None, "fell": False}).splitlines() == [
        "  S_t     1.5",
        "  fell  False",
    ]


def test_summary_of_an_unfinished_run(tmp_path):
    (tmp_path / "config.yaml").write_text(
        "env: {id: HunterSlope-v1}\nfitness: S_t\nseed: 3\nga: {generations: 5}\n"
    )
    (tmp_path / "logbook.csv").write_text(
        "gen,evals,reused,failed,min,mean,max,std,best_stride_m,wall_s,evals_per_s\n"
        "1,4,0,0,1.0,2.0,3.0,0.5,0.08,2.0,2.0\n"
        "2,4,0,0,2.0,3.0,4.0,0.5,0.07,2.0,2.0\n"
    )
    (tmp_path / "best.json").write_text(
        json.dumps(
            {
                "fitness_key": "S_t",
                "fitness": 4.0,
                "generation": 2,
                "genes": {"stride_m": 0.07},
                "action": {"stride_m": 0.07, "mass_kg": 18.0},
                "score": {"S_t": 4.0},
            }
        )
    )
    lines = summary(tmp_path).splitlines()
    assert lines[0] == (
        f"run {tmp_path}: HunterSlope-v1, fitness S_t, seed 3, 2/5 generations, "
        f"incomplete (resume with: evolve resume {tmp_path})"
    )
    assert "8 evaluations in 4.0 s of generations (2.00 evals/s)" in lines
    assert "best: S_t = 4 (generation 2)" in lines
    assert [ln.split() for ln in lines if ln.strip().startswith(("stride_m", "mass_kg"))] == [
        ["stride_m", "0.07", "yes"],
        ["mass_kg", "18", "fixed"],
    ]


def test_scenario_table_of_the_best():
    records = [
        {
            "scenario": 0,
            "course": "slope1",
            "reset_seed": 12,
            "fitness": 25.5,
            "outcome": "reached_end",
        },
        {"scenario": 1, "course": "slope2", "reset_seed": 7, "fitness": 0.25, "outcome": "fell"},
        {"scenario": 2, "course": None, "reset_seed": 9, "fitness": -1.0, "outcome": "unstable"},
    ]
    assert scenario_table(records, "S_t").splitlines() == [
        "on its 3 scenario(s): reached the end 1/3, fell 1/3",
        "scenario  course  seed  reached  fell   S_t      outcome",
        "--------  ------  ----  -------  ----  ----  -----------",
        "       0  slope1    12      yes    no  25.5  reached_end",
        "       1  slope2     7       no   yes  0.25         fell",
        "       2       -     9       no    no    -1     unstable",
    ]
