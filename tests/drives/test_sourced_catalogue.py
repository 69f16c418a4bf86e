"""The shipped catalogue of real products (hymac/data/drives-sourced.toml): every entry
names its source, and its values are physically consistent within the tolerances the
datasheets themselves state or their rounding implies."""

from __future__ import annotations

import math
import re
import tomllib
from importlib import resources

import numpy as np
import pytest

from hymac.drives.drive_catalogue import BUNDLED_SERVO_CATALOGUE, load_drive_catalogue

SQRT3 = math.sqrt(3.0)
RPM = 2.0 * math.pi / 60.0


def _half_unit(value) -> float:
    """Relative half unit of the last digit a datasheet number is stated with: "0.60 Nm" or
    0.35 -> 0.005 / value (the rounding error bound of that number)."""
    text = str(value).split()[0] if isinstance(value, str) else repr(value)
    mantissa = text.lower().split("e")[0]
    decimals = len(mantissa.split(".")[1]) if "." in mantissa else 0
    exponent = int(text.lower().split("e")[1]) if "e" in text.lower() else 0
    return 0.5 * 10.0 ** (exponent - decimals) / abs(float(text))


def _tag(row) -> str:
    return row["source"].split("]")[0] + "]"


@pytest.fixture(scope="module")
def raw():
    text = resources.files("hymac.data").joinpath(BUNDLED_SERVO_CATALOGUE).read_text()
    return tomllib.loads(text)


@pytest.fixture(scope="module")
def cat():
    return load_drive_catalogue()


def _sources(text: str) -> dict:
    """{tag: description} of the header's "#   [TAG] ..." blocks."""
    header = text.split("title =")[0]
    out, tag = {}, None
    for line in header.splitlines():
        body = line.lstrip("#").strip()
        if line.startswith("#   [") and "]" in body:
            tag = body[: body.index("]") + 1]
            out[tag] = body
        elif tag and line.startswith("#        "):
            out[tag] += " " + body
        else:
            tag = None
    return out


def test_every_entry_names_a_cited_source(raw, cat):
    """Each entry's source names one of the documents described in the file's header; each
    description gives the document's address and the date it was looked up (none is left
    "NOT RECORDED" any more); the catalogue is not marked example/generated."""
    assert not cat.example and not cat.generated
    text = resources.files("hymac.data").joinpath(BUNDLED_SERVO_CATALOGUE).read_text()
    sources = _sources(text)
    for tag, desc in sources.items():
        assert "http" in desc and re.search(r"looked up[^)]*20\d\d-\d\d-\d\d", desc), tag
        assert "NOT RECORDED" not in desc, tag
    for kind in ("servo", "induction", "gearbox"):
        for row in raw.get(kind, []):
            tags = [t for t in sources if t in row["source"]]
            assert tags, f"{row['name']}: its source {row['source']!r} cites no listed document"
    makers = {e.name.split()[0] for e in cat.servos}
    assert {"Beckhoff", "Yaskawa", "Siemens", "WITTENSTEIN", "Kollmorgen"} <= makers
    assert len({e.name.split()[0] for e in cat.inductions}) >= 3
    assert {g.name.split()[0] for g in cat.gearboxes} == {"Beckhoff", "WITTENSTEIN"}
    assert cat.gearboxes


# Kt (stated at the 100 K rating) below the cold sqrt3 Ke by more than the bound of
# test_pmsm_torque_and_voltage_constants_agree: [B6R] itself flags this row ("KT 22-28 %
# below sqrt3 KE"), kept as printed and recorded here rather than "corrected".
KT_BELOW_KE_BOUND = {"Beckhoff AM8023-wEyz 400 V": 0.773}


def test_pmsm_torque_and_voltage_constants_agree(raw, cat):
    """Kt = sqrt 3 Ke for a sinusoidal PMSM in SI units, Ke per RMS line-to-line voltage
    (hymac.drives.pmsm).  Siemens states Kt at 100 K and Ke at 20 degC, each with a
    guaranteed tolerance of +-7.5 % ([S1] Table 4-2): the two may differ by up to 15 %.
    WITTENSTEIN's premo table ([W2]) states both without a temperature: they agree to the
    rounding of their stated digits (Kt two digits, 0.35: +-1.4 %; Ke three: +-0.2 %).
    Kollmorgen ([K1]), Beckhoff ([B6]) and the Siemens 1FK7 data sheets ([S3], for the
    [S2] entries) state Kt at the 100 K rating and Ke cold: hot
    magnets and saturation only lower Kt, so Kt <= sqrt3 Ke to the rounding of the two
    numbers; and Kt >= (1 - 0.12 - 0.10) sqrt3 Ke: NdFeB remanence falls by at most
    ~0.12 %/K over the 100 K rise, and the data carry a +-10 % tolerance ([B3]).  The one
    row [B6R] itself flags beyond that is in KT_BELOW_KE_BOUND."""
    checked, below = set(), {}
    for row, e in zip(raw["servo"], cat.servos):
        m = e.motor
        if m.emf_constant is None:
            continue
        ratio = m.torque_constant / (SQRT3 * m.emf_constant)
        rounding = _half_unit(row["torque_constant"]) + _half_unit(row["emf_constant"])
        if _tag(row) == "[S1]":
            assert abs(ratio - 1.0) <= 0.15, (e.name, ratio)
        elif _tag(row) in ("[K1]", "[B6]", "[S2]"):
            assert ratio <= 1.0 + rounding, (e.name, ratio, rounding)
            if ratio < 1.0 - 0.12 - 0.10:
                below[e.name] = round(ratio, 3)
        else:
            assert abs(ratio - 1.0) <= rounding, (e.name, ratio, rounding)
        checked.add(_tag(row))
    assert checked == {"[S1]", "[W2]", "[K1]", "[B6]", "[S2]"}
    assert below == KT_BELOW_KE_BOUND


# [W2] Tbl-16 itself: Kt I0 misses T0 by more than the rounding of the three numbers for
# these two columns (stator 1D: 0.41 x 2.74 = 1.123 vs 1.09 Nm, +3.1 %; stator 3F:
# 0.54 x 12.2 = 6.588 vs 6.38 Nm, +3.3 %); recorded here rather than "corrected".
# Likewise six Kollmorgen rows ([K1]; e.g. AKM44E 2.04 x 2.90 = 5.916 vs 5.76 Nm, +2.7 %,
# the largest) and one Beckhoff row ([B6]; AM8041-wHyz 0.45 x 5.25 = 2.363 vs 2.40 Nm,
# -1.6 % against a rounding bound of 1.4 %): bounded by 3 %.  (The [K1R] CSV drops
# trailing zeros, so its rounding bound is if anything wider than the printed one.)
M0_BEYOND_ROUNDING = {"WITTENSTEIN premo motor 320 V stator 1D": 0.035,
                      "WITTENSTEIN premo motor 320 V stator 3F": 0.035,
                      "Kollmorgen AKM23D 400 V": 0.03, "Kollmorgen AKM33C 400 V": 0.03,
                      "Kollmorgen AKM42E 400 V": 0.03, "Kollmorgen AKM44E 400 V": 0.03,
                      "Kollmorgen AKM51G 400 V": 0.03, "Kollmorgen AKM54K 400 V": 0.03,
                      "Beckhoff AM8041-wHyz 400 V": 0.03,
                      # [S2] M0, I0 (catalogue) against [S3] kT (data sheet): up to 2.1 %
                      "Siemens 1FK7060-2AF7": 0.03, "Siemens 1FK7060-3BF7": 0.03,
                      "Siemens 1FK7101-2AC7": 0.03, "Siemens 1FK7101-3BC7": 0.03,
                      "Siemens 1FK7103-2AC7": 0.03, "Siemens 1FK7103-3BC7": 0.03,
                      "Siemens 1FK7105-2AC7": 0.03, "Siemens 1FK7105-3BC7": 0.03}


def test_pmsm_torque_current_and_power_consistency(raw, cat):
    """M0 = Kt I0 (Beckhoff [B2], Siemens [S1], WITTENSTEIN [W2] state Kt with I0 and T0)
    to the rounding of the three stated numbers (first order: the sum of their relative
    half units, e.g. 0.35 x 1.73 vs 0.60: 1.4 + 0.3 + 0.8 = 2.5 %), except the two premo
    columns of M0_BEYOND_ROUNDING (bounded by 3.5 %, and exactly those two); Kt I_N >= T_N
    where only the rated point is given (Yaskawa [Y1] states Kt at 20 degC and T_N at
    100 degC: the hot magnets lose ~0.1 %/K, so Kt I_N exceeds T_N by up to ~12 %); and the
    stated rated output = T_N w_N to the rounding of the stated output (two significant
    digits, e.g. "1.5 kW": +-3.3 %)."""
    beyond = set()
    for row, e in zip(raw["servo"], cat.servos):
        m = e.motor
        if "stall_current" in row and "torque_constant" in row:
            err = abs(m.torque_constant * row["stall_current"] / m.stall_torque - 1.0)
            bound = (_half_unit(row["torque_constant"]) + _half_unit(row["stall_current"])
                     + _half_unit(row["stall_torque"]))
            if err > bound:
                beyond.add(e.name)
                bound = M0_BEYOND_ROUNDING.get(e.name, bound)
            assert err <= bound, (e.name, err, bound)
        elif "stall_current" in row:            # Kt derived as M0 / I0 (Beckhoff [B1])
            assert m.torque_constant * row["stall_current"] == pytest.approx(
                m.stall_torque, rel=1e-12), e.name
        elif "rated_current" in row:
            ratio = m.torque_constant * row["rated_current"] / m.rated_torque
            assert 1.0 <= ratio <= 1.12, (e.name, ratio)
        if e.stated_rated_power is not None:
            assert m.rated_torque * m.rated_speed == pytest.approx(e.stated_rated_power,
                                                                   rel=0.034), e.name
        assert m.peak_torque >= m.stall_torque >= m.rated_torque
        assert m.max_speed >= m.rated_speed
        if m.resistance and m.inductance:
            # Siemens' electrical time constant T_el = L_D / R_ph = 7 ms ([S1]), to rounding
            if e.name == "Siemens 1FT7044-AK7":
                assert m.inductance / m.resistance == pytest.approx(7e-3, rel=0.05)
        # the motor reaches its rated point within the bus voltage (voltage limit)
        assert float(m.peak_envelope(m.rated_speed)) >= m.rated_torque, e.name
    assert beyond == set(M0_BEYOND_ROUNDING)


def test_premo_table_is_electrically_consistent(raw, cat):
    """[W2] Tbl-16: the electrical time constant tau_e = L_tt / R_tt of the same column (to
    the rounding of tau_e's own two or three digits plus those of L_tt and R_tt); the
    no-load speed n0 at U_D = 320 V lies 0-3 % below the ideal V_dc / (sqrt3 p psi) of
    hymac.drives.pmsm (linear space-vector limit; the drive's voltage drops take the rest);
    the peak torque Tmax <= Kt Imax (saturation); and the entry's rated speed, which the
    table does not give, is the voltage-limit corner of T0 rounded down to 10 rpm, as its
    "assumed" says: T0 is reachable at it and not 10 rpm above it."""
    rows = [(row, e) for row, e in zip(raw["servo"], cat.servos) if _tag(row) == "[W2]"]
    assert len(rows) == 6
    tau_e = {"1C": 0.69, "2C": 1.08, "1D": 1.36, "2D": 2.00, "1F": 2.16, "3F": 4.25}  # [ms]
    for row, e in rows:
        m = e.motor
        stator = e.name.split()[-1]
        # phase values are half the terminal-to-terminal ones (star): the ratio is the same
        bound = (_half_unit(tau_e[stator]) + _half_unit(row["resistance_line_line"])
                 + _half_unit(row["inductance_line_line"]))
        assert m.inductance / m.resistance * 1e3 == pytest.approx(tau_e[stator],
                                                                    rel=bound), e.name
        assert 0.0 <= 1.0 - m.max_speed / m.no_load_speed <= 0.03, e.name
        assert m.peak_torque <= m.torque_constant * row["peak_current"], e.name
        assert float(m.continuous_envelope(m.rated_speed)) >= m.stall_torque, e.name
        assert float(m.continuous_envelope(m.rated_speed + 10 * RPM)) < m.stall_torque, e.name
        assert any("rated_speed" in a for a in e.assumed), e.name
        # a closed-loop (current-loop) simulation needs R and L: this table has them
        assert m.resistance > 0 and m.inductance > 0 and m.pole_pairs == 4


def test_induction_rated_point_slip_and_power_balance(cat):
    """P_N = T_N w_N (stated torque to 2-3 digits: 2 %); P_N = eta sqrt3 V I cos(phi) (the
    current's 2-3 digits: 5 %); the rated slip from the rated speed and the poles lies in
    (0, 0.1), as for small cage motors; the breakdown torque exceeds the locked-rotor one
    is not required, but both exceed 1."""
    for e in cat.inductions:
        m = e.motor
        assert m.rated_torque * m.rated_speed == pytest.approx(m.rated_power, rel=0.02), e.name
        p_el = SQRT3 * m.voltage * m.rated_current * m.power_factor
        assert m.efficiency * p_el == pytest.approx(m.rated_power, rel=0.05), e.name
        ns = 60.0 * m.frequency / m.pole_pairs          # rpm
        slip = 1.0 - m.rated_speed * 60 / (2 * math.pi) / ns
        assert 0.0 < slip < 0.1 and slip == pytest.approx(m.rated_slip, rel=1e-12), e.name
        assert m.breakdown_torque_ratio > 1.0 and (m.locked_rotor_torque_ratio or 2.0) > 1.0


def test_gearboxes_are_consistent(raw, cat):
    """Efficiency in (0.9, 1] (a planetary stage loses ~3 %), peak (T2B) >= nominal (T2N)
    output torque, n1N <= n1Max, J1 > 0.  Beckhoff AG3400 ([B4], [B5]): 97 % for one
    stage and 95 % for two, 1-stage ratios <= 10 and 2-stage ratios >= 9 (a planetary
    stage gives 3-10), and the 2-stage n1Max at least the 1-stage one of the same size."""
    for g in cat.gearboxes:
        assert 0.9 <= g.efficiency <= 1.0
        assert g.peak_torque >= g.nominal_torque
        assert g.nominal_input_speed is None or g.nominal_input_speed <= g.max_input_speed
        assert g.inertia > 0
    sizes = {}
    for row, g in zip(raw["gearbox"], cat.gearboxes):
        if "AG3400" not in g.name:
            continue
        stages = 1 if "1-stage" in row["source"] else 2
        assert g.efficiency == {1: 0.97, 2: 0.95}[stages], g.name
        assert (g.ratio <= 10) if stages == 1 else (g.ratio >= 9), g.name
        sizes.setdefault(g.name.split()[2], {}).setdefault(stages, set()).add(g.max_input_speed)
    assert {"NPT005", "NPT015", "NPT025", "NPT035"} <= set(sizes)
    for size, by_stage in sizes.items():
        if 1 in by_stage and 2 in by_stage:
            assert min(by_stage[2]) >= max(by_stage[1]), size
    assert max(g.ratio for g in cat.gearboxes) >= 40


def test_sourced_servo_with_r_and_l_runs_its_closed_loop(raw, cat):
    """With the sourced servos that state R and L ([S1], [W2], [K1], [B6]), sizing the
    thesis rig's R-R motion in the hybrid arrangement chooses a real motor and runs its
    current/velocity/position cascade (the Yaskawa entries, without R and L, cannot:
    test_drive_sizing).  The cascade's current-loop integral time (modulus optimum:
    T_i = L/R) is the chosen motor's electrical time constant L_tt / R_tt from its table
    row, to the rounding of those two numbers (and, where the table states tau_e itself,
    to that number's rounding too)."""
    from hymac.config import load_rig
    from hymac.drives.drive_catalogue import DriveCatalogue
    from hymac.studies.drive_sizing import size_drives

    with_rl = tuple(e for e in cat.servos if e.motor.resistance > 0 and e.motor.inductance > 0)
    assert {e.name.split()[0] for e in with_rl} == {"Siemens", "WITTENSTEIN", "Kollmorgen",
                                                     "Beckhoff"}
    sub = DriveCatalogue(with_rl, cat.inductions, cat.gearboxes, "sourced, with R and L")
    result = size_drives(load_rig(None), sub, ["rr"])
    s = result.motions["rr"]["hybrid"]
    assert s.closed_loop is not None
    d = result.summary()["motions"]["rr"]["arrangements"]["hybrid"]["servo"]
    name = sub.servos[s.servo.chosen[0]].name
    row = next(r for r in raw["servo"] if r["name"] == name)
    r_key = "resistance_line_line" if "resistance_line_line" in row else "resistance_phase"
    l_key = "inductance_line_line" if "inductance_line_line" in row else "inductance_phase"
    r_val = float(row[r_key])
    l_val = float(row[l_key].split()[0]) * 1e-3                  # stated in mH
    bound = _half_unit(row[r_key]) + _half_unit(row[l_key])
    assert d["closed_loop"]["gains"]["ti_i_s"] == pytest.approx(l_val / r_val, rel=bound)
    stated = {"WITTENSTEIN premo motor 320 V stator 1C": 0.69e-3,   # [W2] Tbl-16
              "Siemens 1FT7044-AK7": 7e-3}                           # [S1] Table 4-8
    if name in stated:
        assert d["closed_loop"]["gains"]["ti_i_s"] == pytest.approx(
            stated[name], rel=bound + _half_unit(stated[name] * 1e3))
    err = d["closed_loop"]["following_error_shaft_rad"]
    assert np.isfinite(err) and err > 0


# [B1] (v2.4, 2015) "Documented motors" rows as the search tool shows them at
# https://manualmachine.com/beckhoff/am8000/1503520-user-manual: standstill torque [Nm],
# standstill current [A], rated speed at 400 V AC [rpm].  [B6] (v4.9.1, 2023) is a later
# edition of the same manual; its 400 V rows must repeat these numbers.
B1_DOCUMENTED_400V = {
    "AM8021-wByz": (0.50, 0.85, 8000), "AM8021-wDyz": (0.50, 1.60, 9000),
    "AM8022-wDyz": (0.80, 1.50, 8000), "AM8022-wEyz": (0.80, 2.44, 9000),
    "AM8023-wEyz": (1.20, 2.20, 8000), "AM8023-wFyz": (1.20, 3.40, 9000),
    "AM8031-wCyz": (1.37, 1.00, 3000), "AM8031-wDyz": (1.38, 1.95, 6000),
    "AM8031-wFyz": (1.40, 3.20, 9000), "AM8032-wDyz": (2.38, 1.70, 3000),
    "AM8032-wEyz": (2.37, 2.95, 6000), "AM8032-wHyz": (2.37, 5.10, 9000),
    "AM8033-wEyz": (3.20, 2.10, 3000), "AM8033-wFyz": (3.22, 4.10, 6000),
    "AM8033-wJyz": (3.22, 6.80, 9000), "AM8041-wDyz": (2.37, 1.65, 3000),
    "AM8041-wEyz": (2.45, 3.00, 6000)}


def test_beckhoff_b6_rows_repeat_the_earlier_edition(raw, cat):
    """The AM8000 400 V rows taken from [B6R] (an open-source extraction of the v4.9.1
    manual) repeat, digit for digit, the standstill torque, standstill current and 400 V
    rated speed of the v2.4 edition's "Documented motors" table [B1] for every motor both
    show: an independent check that the extraction reproduces Beckhoff's numbers."""
    rows = {r["name"].split()[1]: r for r in raw["servo"] if _tag(r) == "[B6]"}
    seen = set(B1_DOCUMENTED_400V) & set(rows)
    assert len(seen) == len(B1_DOCUMENTED_400V)
    for motor in seen:
        r = rows[motor]
        m0, i0, n400 = B1_DOCUMENTED_400V[motor]
        assert float(r["stall_torque"].split()[0]) == m0, motor
        assert r["stall_current"] == i0, motor
        assert float(r["rated_speed"].split()[0]) == n400, motor


# [B6] AM802x: M0max slightly above KT x I0max (by 1.4-2.8 %, beyond the rounding of the
# three numbers): recorded, not corrected.
PEAK_ABOVE_KT_IMAX = {"Beckhoff AM8022-wDyz 400 V", "Beckhoff AM8023-wEyz 400 V",
                      "Beckhoff AM8023-wFyz 400 V"}


def test_peak_torque_saturates(raw, cat):
    """Where a table states both peak torque and peak current ([W2], [K1], [B6]), the peak
    torque does not exceed Kt I_max beyond the rounding of the three numbers: the magnetic
    circuit saturates, so the torque per ampere falls at high current (for [K1] and [B6]
    Tp/(Kt Ip) is 0.78-0.93).  Exceptions: PEAK_ABOVE_KT_IMAX, bounded by 3 %."""
    above = set()
    for row, e in zip(raw["servo"], cat.servos):
        if "peak_current" not in row or "peak_torque" not in row:
            continue
        m = e.motor
        ratio = m.peak_torque / (m.torque_constant * row["peak_current"])
        bound = (_half_unit(row["torque_constant"]) + _half_unit(row["peak_current"])
                 + _half_unit(row["peak_torque"]))
        if ratio > 1.0 + bound:
            above.add(e.name)
            bound = 0.03
        assert ratio <= 1.0 + bound, (e.name, ratio, bound)
    assert above == PEAK_ABOVE_KT_IMAX


def test_motive_rows_are_self_consistent(raw, cat):
    """[M1] states some quantities twice per row, which checks that each value was read
    from its own column: the rated torque Cn = P_N 9550 / n_N and the rated current
    In = P_N / (sqrt3 400 V eta cos phi) to the rounding of the printed numbers (P_N is the
    exact nominal rating); each torque ratio times Cn gives the torque in Nm printed in its
    own column (kept in the entry's "derived" note) to the rounding of the ratio (two
    digits) and of Cn; and Cmax >= Cs, since the breakdown torque is the maximum of the
    torque-speed curve that the locked-rotor torque lies on."""
    rows = [(row, e) for row, e in zip(raw["induction"], cat.inductions) if _tag(row) == "[M1]"]
    assert len(rows) == 22
    for row, e in rows:
        m = e.motor
        bound = _half_unit(row["rated_torque"]) + _half_unit(row["rated_speed"])
        assert m.rated_torque * m.rated_speed / m.rated_power == pytest.approx(1.0, abs=bound)
        eta_percent = round(row["efficiency"] * 100, 1)
        bound = (_half_unit(row["rated_current"]) + _half_unit(f"{eta_percent:.1f}")
                 + _half_unit(row["power_factor"]))
        p_el = SQRT3 * 400.0 * row["rated_current"] * row["power_factor"] * row["efficiency"]
        assert p_el / m.rated_power == pytest.approx(1.0, abs=bound), e.name
        found = re.search(r"Cmax \(Nm\) = ([\d.]+) and Cs \(Nm\) = ([\d.]+)", e.derived[0])
        t_max, t_s = float(found.group(1)), float(found.group(2))
        for ratio, torque, key in ((m.breakdown_torque_ratio, t_max, "breakdown_torque_ratio"),
                                   (m.locked_rotor_torque_ratio, t_s,
                                    "locked_rotor_torque_ratio")):
            bound = _half_unit(row[key]) + _half_unit(row["rated_torque"]) + _half_unit(
                found.group(1 if key.startswith("b") else 2))
            assert ratio * m.rated_torque / torque == pytest.approx(1.0, abs=bound), (e.name,
                                                                                       key)
        assert m.breakdown_torque_ratio >= m.locked_rotor_torque_ratio, e.name


def test_wittenstein_sp_gearboxes_are_consistent(raw, cat):
    """[W3] SP+ MF: 97 % efficiency for one stage and 94 % for two; one-stage ratios 3-10
    and two-stage ratios >= 16; n1N <= n1Max, and the two-stage n1Max at least the
    one-stage one of the same size; and, within one size, stage count and clamping hub,
    the input inertia J1 does not grow with the ratio (the planet carriers and output
    parts are referred to the input through 1/i^2, so only the sun stage and hub remain)."""
    groups = {}
    for row, g in zip(raw["gearbox"], cat.gearboxes):
        if _tag(row) != "[W3]":
            continue
        stages = 1 if "1-stage" in row["source"] else 2
        assert g.efficiency == {1: 0.97, 2: 0.94}[stages], g.name
        assert (3 <= g.ratio <= 10) if stages == 1 else (g.ratio >= 16), g.name
        assert g.nominal_input_speed <= g.max_input_speed, g.name
        size = g.name.split()[3]
        groups.setdefault((size, stages), []).append(g)
    assert {size for size, _ in groups} == {"060", "075"}
    for (size, stages), items in groups.items():
        items.sort(key=lambda g: g.ratio)
        inertias = [g.inertia for g in items]
        assert all(b <= a for a, b in zip(inertias, inertias[1:])), (size, stages, inertias)
        if stages == 2:
            assert min(g.max_input_speed for g in items) >= max(
                g.max_input_speed for g in groups[(size, 1)])


# [S3] 1FK7032-2AK7: L_D / R_ph = 17.3 mH / 5.05 Ohm = 3.426 ms against its stated 3.45 ms
# (-0.7 %, beyond the 0.5 % rounding of the three numbers): recorded, not corrected.
TAU_E_BEYOND_ROUNDING = {"Siemens 1FK7032-2AK7"}


def test_siemens_1fk7_electrical_time_constant(raw, cat):
    """Each [S3] data sheet states the electrical time constant T_el beside R_ph and L_D
    (kept in the entry's "derived" note): L_D / R_ph = T_el to the rounding of the three
    numbers, except TAU_E_BEYOND_ROUNDING (bounded by 1 %).  And the [S2] rating (M0, MN
    at nN) lies inside the voltage limit at a 400 V line for every entered winding (the
    one that does not, 1FK7062-2AC7, is not entered, as the file's header says)."""
    rows = [(row, e) for row, e in zip(raw["servo"], cat.servos) if _tag(row) == "[S2]"]
    assert len(rows) == 60
    beyond = set()
    for row, e in rows:
        m = e.motor
        found = re.search(r"T_el = ([\d.]+) ms", e.derived[0])
        tau = float(found.group(1))
        bound = (_half_unit(row["resistance_phase"]) + _half_unit(row["inductance_phase"])
                 + _half_unit(found.group(1)))
        err = abs(m.inductance / m.resistance * 1e3 / tau - 1.0)
        if err > bound:
            beyond.add(e.name)
            bound = 0.01
        assert err <= bound, (e.name, err, bound)
        # (1 - 1e-12: the envelope interpolates between M0 and MN in floating point)
        assert float(m.continuous_envelope(m.rated_speed)) >= m.rated_torque * (1 - 1e-12), e.name
        assert "Siemens 1FK7062-2AC7" != e.name
    assert beyond == TAU_E_BEYOND_ROUNDING


def test_sourced_catalogue_survives_the_csv_round_trip(cat, tmp_path):
    """The documented CSV form carries every shipped entry (its source included) and reads
    back to the same motor, induction and gearbox models: the file can be edited as a
    spreadsheet without losing a value."""
    from hymac.drives.drive_catalogue import write_drive_catalogue_csv

    back = load_drive_catalogue(write_drive_catalogue_csv(cat, tmp_path / "sourced.csv"))
    assert len(back) == len(cat) and not back.generated
    for a, b in zip(cat.servos, back.servos):
        assert (a.name, a.source) == (b.name, b.source)
        assert a.motor == b.motor.__class__(**{**b.motor.__dict__, "name": a.motor.name})
    for a, b in zip(cat.inductions, back.inductions):
        assert (a.name, a.source) == (b.name, b.source)
        assert a.motor.rated_slip == pytest.approx(b.motor.rated_slip, rel=1e-15)
        assert a.motor.breakdown_slip == pytest.approx(b.motor.breakdown_slip, rel=1e-15)
        assert a.motor.locked_rotor_torque_ratio == b.motor.locked_rotor_torque_ratio, a.name
    assert back.gearboxes == cat.gearboxes


def test_the_readme_names_every_servo_without_r_and_l():
    # README ("sourced" drive catalogue): the entries with no winding R and L (which cannot
    # run the closed-loop check) are the Yaskawa Sigma-7 ones and the AM8011/12/13, whose
    # Documented-motors rows [B1] give no R or L; the claim and the file agree
    from pathlib import Path
    from hymac.drives.drive_catalogue import load_drive_catalogue
    readme = (Path(__file__).resolve().parents[2] / "README.md").read_text()
    cat = load_drive_catalogue("drives-sourced.toml")
    no_rl = {e.name for e in cat.servos if e.motor.resistance == 0 or e.motor.inductance == 0}
    beckhoff = {n for n in no_rl if n.startswith("Beckhoff")}
    assert {n.split("-")[0].split()[1] for n in beckhoff} == {"AM8011", "AM8012", "AM8013"}
    assert all(n.startswith(("Yaskawa", "Beckhoff AM801")) for n in no_rl)
    assert "but the Yaskawa ones and the three smallest Beckhoff motors (AM8011/12/13)" in \
        " ".join(readme.split())
