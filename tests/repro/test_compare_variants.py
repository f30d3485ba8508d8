"""`quadsim compare --variant` runs every controller once more per variant, side by side."""

from __future__ import annotations

from pathlib import Path

from quadsim.cli.main import main
from quadsim.sinks.run_folder import read_run


def test_ground_effect_variant_column(tmp_path: Path, capsys) -> None:
    code = main(
        [
            "compare",
            "tilted_deck",
            "--controllers",
            "ladrc",
            "--duration",
            "1.5",
            "--no-plots",
            "--variant",
            "no-ge:vehicle.ground_effect.enabled=false",
            "--out",
            str(tmp_path),
        ]
    )
    assert code == 0
    header = (tmp_path / "comparison.md").read_text().split("| metric |")[1].splitlines()[0]
    assert "`ladrc`" in header and "`ladrc/no-ge`" in header
    run = read_run(tmp_path / "runs" / "ladrc--no-ge")  # a complete run folder
    assert run.info["controller"] == "ladrc"
    assert run.info["document"]["vehicle"]["ground_effect"]["enabled"] is False
    assert (run.path / "metrics.json").is_file()
    assert "--variant no-ge:vehicle.ground_effect.enabled=false" in capsys.readouterr().out


def test_bad_variant_is_a_user_error(capsys) -> None:
    assert main(["compare", "hover", "--variant", "nocolon"]) == 2
    assert "NAME:KEY.PATH=VALUE" in capsys.readouterr().err
