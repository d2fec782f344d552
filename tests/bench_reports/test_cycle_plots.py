import math

import pytest

from bench_reports.cycle_plots import per_cylinder, plot_cycles


def rows_csv_style(n=5):
    return [{"cycle": c, "speed_rpm": 1180.0 - c, "rack_mm": 4.0 + c, "torque_nm": 100.0 * c, "load_pct": 10.0 * c,
             "boost_bar": 1.0 + 0.01 * c, "tc_speed_rpm": 17000.0 + c,
             **{f"fuel_mg_{i}": 40.0 + i + c for i in range(1, 7)},
             **{f"pmax_main_bar_{i}": 80.0 + i for i in range(1, 7)}} for c in range(n)]


def test_per_cylinder_reads_lists_and_numbered_keys():
    assert per_cylinder({"fuel_mg": [1, 2, 3, 4, 5, 6]}, "fuel_mg") == [1.0, 2.0, 3.0, 4.0, 5.0, 6.0]
    assert per_cylinder(rows_csv_style()[2], "fuel_mg") == [43.0, 44.0, 45.0, 46.0, 47.0, 48.0]
    assert all(math.isnan(v) for v in per_cylinder({}, "fuel_mg"))


def test_plot_cycles_writes_a_png_for_both_row_forms(tmp_path):
    a = plot_cycles(rows_csv_style(), tmp_path / "a" / "cycles.png", "csv rows")
    msg_rows = [{**{k: v for k, v in r.items() if not k[-1].isdigit()},
                 "fuel_mg": per_cylinder(r, "fuel_mg"), "pmax_main_bar": per_cylinder(r, "pmax_main_bar")}
                for r in rows_csv_style()]
    b = plot_cycles(msg_rows, tmp_path / "b.png")
    for p in (a, b):
        assert p.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and p.stat().st_size > 10_000


def test_plot_cycles_refuses_no_rows(tmp_path):
    with pytest.raises(ValueError, match="no cycles"):
        plot_cycles([], tmp_path / "x.png")
