"""Rotor surfaces: the ROSCO table reader/writer, spline, patches, analytic."""

import numpy as np
import pytest
from scipy.interpolate import CubicSpline

import windctl
from windctl import ModelDomainError
from windctl.model.rotor import (AnalyticSurface, TableSurface, RotorTable,
                           RotorTableError, read_rotor_table,
                           write_rotor_table, is_rotor_surface,
                           bicubic_eval, bicubic_kernels)
from windctl.model.turbines import data_file

PATH = data_file("Cp_Ct_Cq.NREL5MW.txt")
LINES = open(PATH, encoding="utf-8").read().splitlines(keepends=True)


@pytest.fixture(scope="module")
def surface():
    return TableSurface(PATH)


def test_reader_matches_the_file_read_independently():
    t = read_rotor_table(PATH)
    # independent parse: numeric lines in file order
    rows = [list(map(float, ln.split())) for ln in LINES
            if ln.strip() and not ln.lstrip().startswith("#")]
    assert len(rows) == 3 + 3 * 26
    np.testing.assert_array_equal(t.pitch, rows[0])
    np.testing.assert_array_equal(t.tsr, rows[1])
    assert t.wind_speed == rows[2][0] == 11.4
    for k, key in enumerate(("cp", "ct", "cq")):
        np.testing.assert_array_equal(getattr(t, key),
                                      rows[3 + 26 * k: 3 + 26 * (k + 1)])
    assert t.name == "NREL-5MW"
    assert t.pitch.size == 36 and t.tsr.size == 26


@pytest.mark.parametrize("key", ["cp", "ct", "cq"])
def test_spline_reproduces_the_grid(surface, key):
    t = surface.table
    lam, beta = np.meshgrid(t.tsr, t.pitch, indexing="ij")
    got = getattr(surface, key)(lam, beta)
    np.testing.assert_allclose(got, getattr(t, key), rtol=0, atol=1e-12)


def _not_a_knot_tensor(t, lam, beta):
    """Independent bicubic interpolation: 1-D not-a-knot cubic splines
    along λ in each column, then along β (FITPACK's s=0 spline with knots
    at the interior nodes but the second and last-but-one is exactly the
    not-a-knot spline, so the two must agree)."""
    along_lam = CubicSpline(t.tsr, t.cp, axis=0, bc_type="not-a-knot")(lam)
    return CubicSpline(t.pitch, along_lam, bc_type="not-a-knot")(beta)


def test_spline_between_nodes_is_the_not_a_knot_bicubic(surface):
    rng = np.random.default_rng(1)
    lam = rng.uniform(2.0, 14.5, 200)
    beta = rng.uniform(-5.0, 30.0, 200)
    ref = np.array([_not_a_knot_tensor(surface.table, a, b)
                    for a, b in zip(lam, beta)])
    np.testing.assert_allclose(surface.cp(lam, beta), ref, atol=1e-12)


def test_spline_is_smooth_across_the_nodes(surface):
    """C² across every interior grid line: second derivatives just left
    and right of a node agree (a kink or a jump would not)."""
    t, spl = surface.table, surface.spline()
    eps = 1e-7
    betas = np.linspace(-4.7, 29.3, 15)
    for x in t.tsr[1:-1]:
        for d in ((1, 0), (2, 0), (0, 1), (1, 1)):
            left = spl.ev(x - eps, betas, dx=d[0], dy=d[1])
            right = spl.ev(x + eps, betas, dx=d[0], dy=d[1])
            np.testing.assert_allclose(left, right, atol=1e-5)
    lams = np.linspace(2.2, 14.3, 15)
    for y in t.pitch[1:-1]:
        left = spl.ev(lams, y - eps, dy=2)
        right = spl.ev(lams, y + eps, dy=2)
        np.testing.assert_allclose(left, right, atol=1e-5)


def test_gradient_is_the_derivative_of_the_value(surface):
    rng = np.random.default_rng(2)
    lam = rng.uniform(2.1, 14.4, 50)
    beta = rng.uniform(-4.9, 29.9, 50)
    dl, db = surface.gradient(lam, beta)
    h = 1e-6
    np.testing.assert_allclose(
        dl, (surface.cp(lam + h, beta) - surface.cp(lam - h, beta)) / (2 * h),
        atol=1e-7)
    np.testing.assert_allclose(
        db, (surface.cp(lam, beta + h) - surface.cp(lam, beta - h)) / (2 * h),
        atol=1e-7)


@pytest.mark.parametrize("key", ["cp", "ct", "cq"])
def test_hermite_patches_equal_the_spline(surface, key):
    lam_n, beta_n, coeffs = surface.hermite_patches(key)
    assert coeffs.shape == (25, 35, 4, 4)
    rng = np.random.default_rng(3)
    lam = np.concatenate([rng.uniform(2.0, 14.5, 2000), surface.table.tsr,
                          [2.0, 14.5]])
    beta = np.concatenate([rng.uniform(-5.0, 30.0, 2000),
                           surface.table.pitch[:26], [-5.0, 30.0]])
    f, fl, fb = bicubic_eval(coeffs, lam_n, beta_n, lam, beta)
    spl = surface.spline(key)
    np.testing.assert_allclose(f, spl.ev(lam, beta), atol=1e-12)
    np.testing.assert_allclose(fl, spl.ev(lam, beta, dx=1), atol=1e-11)
    np.testing.assert_allclose(fb, spl.ev(lam, beta, dy=1), atol=1e-11)


def test_hermite_patches_are_continuous_cell_to_cell(surface):
    """Each cell is its own polynomial: the value and both slopes must
    agree on the shared edges (t = 1 of a cell, t = 0 of the next)."""
    lam_n, beta_n, c = surface.hermite_patches()
    u = np.linspace(0, 1, 7)
    powers = u[:, None] ** np.arange(4)            # (7, 4)
    dpowers = np.zeros_like(powers)
    dpowers[:, 1:] = np.arange(1, 4) * u[:, None] ** np.arange(3)
    hx = np.diff(lam_n)
    for i in range(c.shape[0] - 1):
        for j in range(0, c.shape[1], 5):
            end = c[i, j].sum(axis=0) @ powers.T          # t = 1
            start = c[i + 1, j][0] @ powers.T             # t = 0
            np.testing.assert_allclose(end, start, atol=1e-12)
            slope_end = (np.arange(4) @ c[i, j]) @ powers.T / hx[i]
            slope_start = c[i + 1, j][1] @ powers.T / hx[i + 1]
            np.testing.assert_allclose(slope_end, slope_start, atol=1e-10)
            dend = c[i, j].sum(axis=0) @ dpowers.T
            dstart = c[i + 1, j][0] @ dpowers.T
            np.testing.assert_allclose(dend, dstart, atol=1e-10)


def test_bicubic_kernels_compile_with_numba(surface):
    numba = pytest.importorskip("numba")
    point, evaluate = bicubic_kernels(numba.njit)
    lam_n, beta_n, coeffs = surface.hermite_patches()
    rng = np.random.default_rng(4)
    lam = rng.uniform(2.0, 14.5, 500)
    beta = rng.uniform(-5.0, 30.0, 500)
    f, fl, fb = evaluate(coeffs, lam_n, beta_n, lam, beta)
    np.testing.assert_allclose(f, surface.cp(lam, beta), atol=1e-12)
    dl, db = surface.gradient(lam, beta)
    np.testing.assert_allclose(fl, dl, atol=1e-11)
    np.testing.assert_allclose(fb, db, atol=1e-11)
    with pytest.raises(ValueError, match="outside the rotor table"):
        point(coeffs, lam_n, beta_n, 1.0, 0.0)


@pytest.mark.parametrize("lam, beta, match", [
    (1.99, 0.0, r"lambda = 1\.99 .*lambda in \[2, 14\.5\]"),
    (14.51, 0.0, r"lambda = 14\.51 .*lambda in \[2, 14\.5\]"),
    (7.0, -5.5, r"beta = -5\.5 .*beta in \[-5, 30\] deg"),
    (7.0, 31.0, r"beta = 31\.0 .*beta in \[-5, 30\] deg"),
    ([7.0, 15.0], 0.0, r"lambda = 15\.0 "),
])
def test_outside_the_table_is_refused(surface, lam, beta, match):
    for method in (surface.cp, surface.gradient, surface.ct, surface.cq):
        with pytest.raises(ModelDomainError, match=match):
            method(lam, beta)


def test_edges_are_inside(surface):
    np.testing.assert_allclose(surface.cp(2.0, -5.0), 0.006673, atol=1e-12)
    np.testing.assert_allclose(surface.cp(14.5, 30.0),
                               surface.table.cp[-1, -1], atol=1e-12)


def test_write_read_identity(tmp_path):
    t = read_rotor_table(PATH)
    out = tmp_path / "Cp_Ct_Cq.copy.txt"
    write_rotor_table(t, out)
    back = read_rotor_table(out)
    assert back == t and back.name == t.name
    again = tmp_path / "again.txt"
    write_rotor_table(back, again)
    assert again.read_text() == out.read_text()


def test_write_read_identity_of_unround_numbers(tmp_path):
    rng = np.random.default_rng(5)
    t = RotorTable(pitch=np.cumsum(rng.uniform(0.1, 1, 5)) - 1.0 / 3,
                   tsr=np.cumsum(rng.uniform(0.1, 1, 6)),
                   cp=rng.uniform(-0.5, 0.59, size=(6, 5)),
                   ct=rng.normal(size=(6, 5)),
                   cq=rng.normal(size=(6, 5)), wind_speed=np.pi, name="x")
    write_rotor_table(t, tmp_path / "t.txt")
    assert read_rotor_table(tmp_path / "t.txt") == t


def _edit(tmp_path, lines, name="bad.txt"):
    path = tmp_path / name
    path.write_text("".join(lines), encoding="utf-8")
    return str(path)


def _line_of(text):
    return next(i for i, ln in enumerate(LINES) if text in ln)


def _malformed_cases():
    pitch = _line_of("Pitch angle") + 1        # index of the data line
    tsr = _line_of("TSR vector") + 1
    cp0 = _line_of("Power coefficient") + 2
    torque = _line_of("Torque coefficient")

    def drop_last_value(i):
        def f(lines):
            lines[i] = " ".join(lines[i].split()[:-1]) + "\n"
        return f

    def replace_cell(i, k, text):
        def f(lines):
            cells = lines[i].split()
            cells[k] = text
            lines[i] = " ".join(cells) + "\n"
        return f

    def swap(i, a, b):
        def f(lines):
            cells = lines[i].split()
            cells[a], cells[b] = cells[b], cells[a]
            lines[i] = " ".join(cells) + "\n"
        return f

    def cut_from(i):
        def f(lines):
            del lines[i:]
        return f

    def delete(i):
        def f(lines):
            del lines[i]
        return f

    def scale_cp(first, factor):
        def f(lines):
            for i in range(first, first + 26):
                lines[i] = " ".join(repr(float(c) * factor)
                                    for c in lines[i].split()) + "\n"
        return f

    return [
        ("pitch length", drop_last_value(pitch),
         rf"line {pitch + 1}: expected 36 entries in the pitch angle "
         r"vector \(deg\) \(line \d+ says so\), got 35"),
        ("tsr length", drop_last_value(tsr),
         rf"line {tsr + 1}: expected 26 entries in the TSR vector"),
        ("row length", drop_last_value(cp0 + 3),
         rf"line {cp0 + 4}: expected 36 values \(one per pitch angle\) in "
         "a row of the power coefficient matrix, got 35"),
        ("non-numeric", replace_cell(cp0 + 1, 4, "0.1x"),
         rf"line {cp0 + 2}: expected numbers in the power coefficient "
         r"matrix, got '0\.1x'"),
        ("nan", replace_cell(cp0, 0, "nan"),
         rf"line {cp0 + 1}: expected finite numbers in the power "
         r"coefficient matrix, got 'nan'"),
        ("non-increasing pitch", swap(pitch, 3, 4),
         rf"line {pitch + 1}: expected the pitch angle vector \(deg\) to "
         r"strictly increase, got -1\.0 followed by -2\.0"),
        ("non-increasing tsr", replace_cell(tsr, 5, "4.0"),
         rf"line {tsr + 1}: expected the TSR vector to strictly increase, "
         r"got 4\.0 followed by 4\.0"),
        ("missing matrix", cut_from(torque),
         r"bad\.txt: missing the torque coefficient matrix"),
        ("missing rows", delete(cp0 + 25),
         r"expected 26 rows \(one per TSR\) in the power coefficient "
         r"matrix \(from line \d+\), got 25"),
        ("cut at 13 of 26 rows", cut_from(cp0 + 13),
         rf"line {cp0 + 13}: expected 26 rows \(one per TSR\) in the power "
         r"coefficient matrix \(from line \d+\), got 13"),
        ("above Betz", scale_cp(cp0, 3.0),
         r"line \d+: the power coefficient reaches Cp = 1\.398 \(TSR "
         r"[\d.]+, pitch [-\d.]+ deg\), above the Betz limit 16/27 = "
         r"0\.5926"),
        ("no values", cut_from(torque + 1),
         rf"line {torque + 1}: expected the values of the torque "
         "coefficient matrix after this comment, got none"),
    ]


@pytest.mark.parametrize("case", _malformed_cases(), ids=lambda c: c[0])
def test_malformed_files_are_refused(tmp_path, case):
    _, edit, match = case
    lines = list(LINES)
    edit(lines)
    path = _edit(tmp_path, lines)
    with pytest.raises(RotorTableError, match=match) as err:
        read_rotor_table(path)
    assert str(err.value).startswith(path)


def test_empty_and_binary_files_are_refused(tmp_path):
    empty = tmp_path / "empty.txt"
    empty.write_text("\n  \n")
    with pytest.raises(RotorTableError, match=r"empty\.txt: the file is "
                                              "empty; expected a rotor"):
        read_rotor_table(empty)
    binary = tmp_path / "table.bin"
    binary.write_bytes(b"\x89PNG\r\n\x1a\n\x00\x00\x00\rIHDR")
    with pytest.raises(RotorTableError, match=r"table\.bin: not a text file "
                                              r"\(a NUL byte at offset 8\)"):
        read_rotor_table(binary)
    latin = tmp_path / "latin.txt"
    latin.write_bytes("# Pitch angle \xe9\n".encode("latin-1"))
    with pytest.raises(RotorTableError, match="not a UTF-8 text file"):
        read_rotor_table(latin)
    with pytest.raises(RotorTableError, match="cannot read"):
        read_rotor_table(tmp_path / "nowhere.txt")


def test_data_before_a_section_and_duplicates_are_refused(tmp_path):
    path = _edit(tmp_path, ["1 2 3\n"] + LINES)
    with pytest.raises(RotorTableError, match="line 1: expected a '#' "
                                              "comment naming a section"):
        read_rotor_table(path)
    i = _line_of("TSR vector")
    path = _edit(tmp_path, LINES + LINES[i:i + 2], "dup.txt")
    with pytest.raises(RotorTableError, match=rf"line {len(LINES) + 1}: "
                       rf"the TSR vector appears twice \(first at line "
                       rf"{i + 1}\)"):
        read_rotor_table(path)


def test_rotor_table_checks_its_arguments():
    ok = dict(pitch=[0, 1, 2, 3], tsr=[1, 2, 3, 4], cp=np.zeros((4, 4)),
              ct=np.zeros((4, 4)), cq=np.zeros((4, 4)), wind_speed=10.0)
    RotorTable(**ok)
    with pytest.raises(ValueError, match="pitch must strictly increase"):
        RotorTable(**{**ok, "pitch": [0, 2, 1, 3]})
    with pytest.raises(ValueError, match=r"cp must have shape .* \(4, 4\), "
                                         r"got \(4, 3\)"):
        RotorTable(**{**ok, "cp": np.zeros((4, 3))})
    with pytest.raises(ValueError, match="tsr must be > 0"):
        RotorTable(**{**ok, "tsr": [0, 1, 2, 3]})
    with pytest.raises(TypeError, match="table must be a RotorTable"):
        write_rotor_table({"cp": 1}, "x.txt")


def test_both_surfaces_follow_the_protocol(surface):
    assert is_rotor_surface(surface) and is_rotor_surface(AnalyticSurface())
    assert not is_rotor_surface(windctl.model.aero.CpCoefficients())


def test_analytic_surface_is_todays_formula():
    s = AnalyticSurface()

    def cp(lam, beta):          # the whole formula (Cp < -1 at λ 14, β 40)
        return windctl.cp(lam, beta, physical=False)
    lam = np.linspace(2, 14, 13)[:, None]
    beta = np.linspace(0, 40, 9)[None, :]
    np.testing.assert_array_equal(s.cp(lam, beta), cp(lam, beta))
    dl, db = s.gradient(lam, beta)
    h = 1e-6
    np.testing.assert_allclose(
        dl, (cp(lam + h, beta) - cp(lam - h, beta)) / (2 * h),
        atol=1e-8)
    np.testing.assert_allclose(
        db, (cp(lam, beta + h) - cp(lam, beta - h)) / (2 * h),
        atol=1e-8)
    with pytest.raises(ModelDomainError, match="beta = -1.5"):
        s.gradient(8.0, -1.5)
    with pytest.raises(TypeError, match="coeffs must be a CpCoefficients"):
        AnalyticSurface(coeffs=(0.4, 116))
