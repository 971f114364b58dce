"""TOML wing files (aerojax.model.wing_file): the examples reproduce paper case 1; bad files fail
with an AerojaxInputError naming the file and the key."""

from pathlib import Path

import pytest

import aerojax
from aerojax import AerojaxInputError, load_wing, wing_from_dict

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"
MODES = (4, 2, 2)


@pytest.fixture(scope="module")
def case1_flutter():
    return float(aerojax.flutter(aerojax.paper_wing(1), MODES).speed)


@pytest.mark.parametrize("name, cls", [("case1_nondimensional.toml", aerojax.NondimensionalWing),
                                       ("case1_dimensional.toml", aerojax.Wing)])
def test_example_reproduces_case1(name, cls, case1_flutter):
    wing = load_wing(EXAMPLES / name)
    assert isinstance(wing, cls)
    assert wing.pitch_rate_moment is True
    speed = float(aerojax.flutter(wing, MODES).speed)
    assert speed == pytest.approx(case1_flutter, rel=1e-10)
    # and the paper's Table 2 value, 4-2-2 (docs/theory.md §9), within the 0.1 % agreement
    assert speed == pytest.approx(102.271, rel=1e-3)


@pytest.mark.parametrize("case, names", [
    (1, ["case1_nondimensional.toml", "case1_dimensional.toml"]),
    (2, ["case2_nondimensional.toml"]),
])
def test_examples_are_the_paper_wings(case, names):
    ref = aerojax.paper_wing(case)
    for name in names:
        wing = aerojax.as_wing(load_wing(EXAMPLES / name))
        assert wing.pitch_rate_moment is True
        for field in ("span", "chord", "a_h", "x_alpha", "mass", "inertia", "ei_flap",
                      "ei_lag", "gj", "c_flap", "c_lag", "c_torsion", "rho"):
            assert float(getattr(wing, field)) == pytest.approx(float(getattr(ref, field)),
                                                                rel=1e-14), (name, field)


def _nd(**changes):
    table = dict(span=0.6299, chord=0.1018, a_h=-0.3, x_alpha=0.22, mu=48.0, r_alpha=0.558,
                 omega_flap=81.7, omega_lag=542.2, omega_torsion=659.7, rho=1.1)
    table.update(changes)
    return {"nondimensional": {k: v for k, v in table.items() if v is not None}}


def test_defaults_and_name(tmp_path):
    wing = wing_from_dict(_nd())
    assert isinstance(wing, aerojax.NondimensionalWing)
    assert float(wing.zeta_flap) == 0.0 and wing.pitch_rate_moment is False
    path = tmp_path / "my_wing.toml"
    path.write_text("[nondimensional]\n" + "\n".join(
        f"{k} = {v}" for k, v in _nd()["nondimensional"].items()))
    assert load_wing(path).name == "my_wing"
    assert load_wing(str(path)).name == "my_wing"


def _write(tmp_path, text, name="wing.toml"):
    path = tmp_path / name
    path.write_text(text)
    return path


ND_BODY = "\n".join(f"{k} = {v}" for k, v in _nd()["nondimensional"].items())


@pytest.mark.parametrize("text, words", [
    ("[nondimensional]\n" + ND_BODY + "\nspan_m = 1.0\n", ["'span_m'", "[nondimensional]",
                                                          "allowed", "omega_torsion"]),
    ("[nondimensional]\n" + ND_BODY.replace("mu = 48.0", "") + "\n", ["missing", "'mu'",
                                                                    "required"]),
    ("[nondimensional]\n" + ND_BODY.replace("mu = 48.0", 'mu = "48"') + "\n",
     ["mu", "'48'", "number"]),
    ("[nondimensional]\n" + ND_BODY.replace("mu = 48.0", "mu = true") + "\n",
     ["mu", "True", "number"]),
    ("[nondimensional]\n" + ND_BODY.replace("mu = 48.0", "mu = nan") + "\n",
     ["mu", "nan", "finite"]),
    ("[nondimensional]\n" + ND_BODY.replace("mu = 48.0", "mu = -48.0") + "\n",
     ["mu", "-48.0", "> 0"]),
    ("[nondimensional]\n" + ND_BODY.replace("a_h = -0.3", "a_h = 1.5") + "\n",
     ["a_h", "1.5", "(-1, 1)"]),
    ("[nondimensional]\n" + ND_BODY.replace("r_alpha = 0.558", "r_alpha = 0.2") + "\n",
     ["r_alpha", "x_alpha"]),
    ("[wing]\nspan = 1.0\n", ["unknown", "'wing'", "dimensional", "nondimensional"]),
    ("name = 'x'\n", ["neither", "exactly one"]),
    ("[nondimensional]\n" + ND_BODY + "\n[dimensional]\nspan = 1.0\n", ["both", "exactly one"]),
    ("nondimensional = 3\n", ["nondimensional", "table"]),
    ("name = 3\n[nondimensional]\n" + ND_BODY + "\n", ["name", "3", "string"]),
    ("[nondimensional]\n" + ND_BODY + "\n[aerodynamics]\npitch_rate_moment = 1\n",
     ["pitch_rate_moment", "true or false"]),
    ("[nondimensional]\n" + ND_BODY + "\n[aerodynamics]\ntheodorsen = true\n",
     ["'theodorsen'", "[aerodynamics]", "pitch_rate_moment"]),
    ("[dimensional]\nspan = 1.0\n", ["missing", "'chord'", "[dimensional]"]),
    ("[nondimensional\nspan = 1.0\n", ["malformed TOML", "line 1"]),
    ("span = = 1\n", ["malformed TOML"]),
])
def test_bad_file_names_file_and_key(tmp_path, text, words):
    path = _write(tmp_path, text)
    with pytest.raises(AerojaxInputError) as info:
        load_wing(path)
    message = str(info.value)
    assert str(path) in message
    for word in words:
        assert word in message
    assert "\n" not in message.strip()


def test_dimensional_validation_is_reported_with_the_key(tmp_path):
    text = (EXAMPLES / "case1_dimensional.toml").read_text().replace(
        "gj = 24.264152114340558", "gj = -1.0")
    path = _write(tmp_path, text)
    with pytest.raises(AerojaxInputError, match=r"\[dimensional\] gj = -1\.0 .* > 0"):
        load_wing(path)
    # negative inertia about the centre of mass
    text = (EXAMPLES / "case1_dimensional.toml").read_text().replace(
        "inertia = 0.0003466756371828812", "inertia = 0.00001")
    with pytest.raises(AerojaxInputError, match="inertia"):
        load_wing(_write(tmp_path, text, "b.toml"))


def test_missing_file_and_directory(tmp_path):
    with pytest.raises(AerojaxInputError, match="not found"):
        load_wing(tmp_path / "nope.toml")
    with pytest.raises(AerojaxInputError, match="directory"):
        load_wing(tmp_path)
    bad = tmp_path / "bin.toml"
    bad.write_bytes(b"\xff\xfe\x00")
    with pytest.raises(AerojaxInputError, match="UTF-8"):
        load_wing(bad)


def test_wing_from_dict_rejects_non_mapping():
    with pytest.raises(AerojaxInputError, match="table"):
        wing_from_dict([1, 2])


STEPPED = (EXAMPLES / "stepped_wing.toml").read_text()


def test_station_table_file_gives_a_spanwise_wing():
    wing = load_wing(EXAMPLES / "stepped_wing.toml")
    assert isinstance(wing, aerojax.SpanwiseWing)
    assert wing.name == "stepped wing with a store" and wing.n_elements == 3
    assert list(map(float, wing.gj)) == [60.0, 45.0, 30.0]
    assert float(wing.masses.chordwise[0]) == -0.02 and float(wing.masses.mass[0]) == 0.15
    # the same wing built in Python
    same = aerojax.SpanwiseWing(
        stations=[0.0, 0.4, 0.8, 1.2], mass=[1.2, 1.0, 0.8], inertia=[0.012, 0.010, 0.008],
        cg_offset=0.005, ei_flap=[120.0, 90.0, 60.0], ei_lag=[6000.0, 4500.0, 3000.0],
        gj=[60.0, 45.0, 30.0], chord=0.2, a_h=-0.2, rho=1.225,
        masses=aerojax.PointMasses(station=[0.8], mass=[0.15], chordwise=[-0.02],
                                   pitch_inertia=[2e-4]))
    a, b = (aerojax.vacuum_modes(w, (6, 4, 2)) for w in (wing, same))
    assert list(map(float, a.frequency_hz)) == list(map(float, b.frequency_hz))


@pytest.mark.parametrize("old, new, words", [
    ("x = [0.0, 0.4, 0.8, 1.2]", "x = [0.0, 0.8, 0.4, 1.2]", ["stations[2] = 0.4", "increase"]),
    ("gj = [60.0, 45.0, 30.0]", "gj = [60.0, -45.0, 30.0]",
     ["[stations]", "gj[1] = -45.0", "element 1", "> 0"]),
    ("gj = [60.0, 45.0, 30.0]", "gj = [60.0, 45.0]", ["gj has 2 entries", "3"]),
    ("chord = 0.2", "chord = [0.2, 0.2]", ["chord has 2 entries", "3"]),
    ("rho = 1.225", "rho = [1.225, 1.2]", ["[stations] rho", "one number"]),
    ("gj = [60.0, 45.0, 30.0]", "gj = [60.0, 'x', 30.0]", ["[stations] gj[1]", "number"]),
    ("station = 0.8 ", "station = 1.5 ", ["masses.station[0] = 1.5", "(mass 0)", "1.2"]),
    ("mass = 0.15 ", "weight = 0.15 ", ["unknown key 'weight'", "[[masses]] 0"]),
    ("station = 0.8 ", "", ["missing required key 'station'", "[[masses]] 0"]),
    ("rho = 1.225", "", ["missing required key 'rho'", "[stations]"]),
])
def test_bad_station_table_file_names_file_station_and_column(tmp_path, old, new, words):
    assert old in STEPPED
    path = _write(tmp_path, STEPPED.replace(old, new, 1))
    with pytest.raises(AerojaxInputError) as info:
        load_wing(path)
    message = str(info.value)
    assert str(path) in message
    for word in words:
        assert word in message, (word, message)


def test_masses_need_a_station_table():
    data = _nd()
    data["masses"] = [{"station": 0.1, "mass": 1.0}]
    with pytest.raises(AerojaxInputError, match=r"\[\[masses\]\] is not allowed with"):
        wing_from_dict(data)
