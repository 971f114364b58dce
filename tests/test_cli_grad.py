"""``aerojax flutter --grad``: the gradient object, against central finite differences."""

import json

import pytest

import aerojax as aj
from aerojax.cli import main


def test_flutter_grad_json(capsys):
    assert main(["flutter", "--case", "1", "--grad", "mu,a_h,x_alpha", "--json"]) == 0
    report = json.loads(capsys.readouterr().out)
    grad = report["gradient"]
    assert set(grad) == {"mu", "a_h", "x_alpha"}
    base = aj.paper_wing_parameters(1)
    for name, h in (("mu", 1e-4), ("a_h", 1e-6), ("x_alpha", 1e-6)):
        x = float(getattr(base, name))
        fd = (float(aj.flutter(base.replace(**{name: x + h})).speed) -
              float(aj.flutter(base.replace(**{name: x - h})).speed)) / (2 * h)
        assert grad[name] == pytest.approx(fd, rel=1e-5)


def test_flutter_grad_bad_name_is_one_line_exit_2(capsys):
    assert main(["flutter", "--case", "1", "--grad", "bogus", "--json"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "bogus" in err[0]
