"""Tests of the design files (serpentail.design.files): loading, dumping, messages, robustness."""

from __future__ import annotations

import dataclasses
import math
import os
import random
import sys
import tomllib
from pathlib import Path

import pytest

from serpentail.design.files import dump_design, load_design, loads_design
from serpentail.design.tail import Segment, TailDesign
from serpentail.errors import DesignError

PAPER_TOML = Path(__file__).parents[1] / "designs" / "paper.toml"
PAPER_TEXT = PAPER_TOML.read_text(encoding="utf-8")


# --------------------------------------------------------------------------- helpers
def assert_same_design(a: TailDesign, b: TailDesign, rel: float = 1e-12) -> None:
    """Field by field: floats with pytest.approx, everything else exactly."""
    assert isinstance(a, TailDesign) and isinstance(b, TailDesign)
    for f in dataclasses.fields(TailDesign):
        if not f.compare:
            continue
        va, vb = getattr(a, f.name), getattr(b, f.name)
        if f.name == "segments":
            assert len(va) == len(vb)
            for sa, sb in zip(va, vb, strict=True):
                assert_same_segment(sa, sb, rel)
        elif isinstance(va, float) or isinstance(vb, float):
            assert va == pytest.approx(vb, rel=rel, abs=1e-15), f.name
        else:
            assert va == vb, f.name


def assert_same_segment(a: Segment, b: Segment, rel: float) -> None:
    assert a.subsegments == b.subsegments
    assert isinstance(a.subsegments, int) and isinstance(b.subsegments, int)
    assert a.spring_stiffness_N_per_m == pytest.approx(b.spring_stiffness_N_per_m, rel=rel)
    assert a.spring_preload_N == pytest.approx(b.spring_preload_N, rel=rel, abs=1e-15)
    assert len(a.cable_angles_rad) == len(b.cable_angles_rad)
    assert a.cable_angles_rad == pytest.approx(b.cable_angles_rad, rel=rel, abs=1e-15)
    if a.disk_mass_kg is None or b.disk_mass_kg is None:
        assert a.disk_mass_kg is None and b.disk_mass_kg is None
    else:
        assert a.disk_mass_kg == pytest.approx(b.disk_mass_kg, rel=rel, abs=1e-15)


def three_segment_design() -> TailDesign:
    deg = math.radians
    return TailDesign(
        name='Odd "tail" \\ ü',
        segments=(
            Segment(2, (deg(-45.0), deg(77.7), deg(200.123456789)), 12345.678, 1.25),
            Segment(4, (deg(370.5), deg(15.25)), 3000.0, -0.5, disk_mass_kg=0.0421),
            Segment(1, (deg(0.1),), 999.9, 0.0, disk_mass_kg=0.0),
        ),
        disk_to_joint_m=0.0375,
        joint_to_disk_m=0.0412,
        hole_radius_m=0.0301,
        spring_radius_m=0.00611,
        spring_joint_offset_m=0.0,
        spring_disk_offset_m=0.00333,
        spring_rest_length_m=0.0199,
        disk_mass_kg=0.0612,
        tip_disk_mass_kg=0.0401,
        joint_center_mass_kg=0.0123,
        disk_com_offset_m=-0.0011,
        tip_com_offset_m=0.0072,
        joint_limit_rad=deg(41.5),
        gravity_m_s2=1.62,
    )


def write(tmp_path: Path, text: str, name: str = "design.toml") -> Path:
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return path


def sub(old: str, new: str, text: str = PAPER_TEXT, count: int = 1) -> str:
    """Replace the first ``count`` occurrences of ``old`` (which must occur)."""
    assert old in text, old
    return text.replace(old, new, count)


def without_line(prefix: str, text: str = PAPER_TEXT) -> str:
    lines = text.splitlines(keepends=True)
    kept = [ln for ln in lines if not ln.startswith(prefix)]
    assert len(kept) == len(lines) - 1, prefix
    return "".join(kept)


def segments_as_table() -> str:
    head = PAPER_TEXT[: PAPER_TEXT.index("[[segments]]")]
    return head + (
        "[segments]\nsubsegments = 3\nspring_stiffness_N_per_m = 7500.0\n"
        "cable_angles_deg = [0.0, 120.0, 240.0]\n"
    )


def assert_one_line(message: str) -> None:
    assert message
    assert len(message.splitlines()) == 1, message
    assert "\n" not in message and "\r" not in message


# --------------------------------------------------------------------------- loading
def test_paper_file_equals_paper_design():
    loaded = load_design(PAPER_TOML)
    assert_same_design(loaded, TailDesign.paper())
    assert loaded.name == "Rone & Ben-Tzvi two-segment tail"
    assert loaded.n_segments == 2 and loaded.cable_names[3] == "2-1"


def test_load_accepts_str_path_and_from_toml():
    assert_same_design(load_design(str(PAPER_TOML)), TailDesign.paper())
    assert_same_design(TailDesign.from_toml(PAPER_TOML), TailDesign.paper())


def test_units_are_converted_to_si(tmp_path):
    text = sub("disk_to_joint_mm = 40.0", "disk_to_joint_mm = 12")  # an integer is fine
    text = sub("disk_g = 58.3", "disk_g = 100.0", text)
    text = sub("cable_angles_deg = [0.0, 120.0, 240.0]", "cable_angles_deg = [90, 180.0]", text)
    design = load_design(write(tmp_path, text))
    assert design.disk_to_joint_m == pytest.approx(0.012, rel=1e-15)
    assert design.disk_mass_kg == pytest.approx(0.1, rel=1e-15)
    assert design.segments[0].cable_angles_rad == pytest.approx((math.pi / 2, math.pi))
    assert design.joint_limit_rad == pytest.approx(math.radians(35.0))


def test_optional_keys_take_defaults(tmp_path):
    text = PAPER_TEXT
    for prefix in (
        "name",
        "gravity_m_s2",
        "joint_limit_deg",
        "disk_com_offset_mm",
        "tip_com_offset_mm",
    ):
        text = without_line(prefix, text)
    text = text.replace("spring_preload_N = 0.0\n", "")
    design = load_design(write(tmp_path, text))
    defaults = {f.name: f.default for f in dataclasses.fields(TailDesign)}
    assert design.name == "" == defaults["name"]
    assert design.gravity_m_s2 == 9.81 == defaults["gravity_m_s2"]
    assert design.joint_limit_rad == math.radians(35.0) == defaults["joint_limit_rad"]
    assert design.disk_com_offset_m == 0.0 and design.tip_com_offset_m == 0.0
    assert all(s.spring_preload_N == 0.0 and s.disk_mass_kg is None for s in design.segments)


def test_segment_disk_mass_override(tmp_path):
    text = sub(
        "cable_angles_deg = [180.0, 300.0, 60.0]",
        "cable_angles_deg = [180.0, 300.0, 60.0]\ndisk_g = 20.5",
    )
    design = load_design(write(tmp_path, text))
    assert design.segments[0].disk_mass_kg is None
    assert design.segments[1].disk_mass_kg == pytest.approx(0.0205, rel=1e-15)
    disks = design.arrays.disk_mass_kg
    assert disks[:3] == pytest.approx([0.0583] * 3)
    assert disks[3:5] == pytest.approx([0.0205] * 2)
    assert disks[5] == pytest.approx(0.04435)  # the tip disk keeps its own mass


def test_byte_order_mark_is_accepted(tmp_path):
    path = tmp_path / "bom.toml"
    path.write_bytes(b"\xef\xbb\xbf" + PAPER_TEXT.encode("utf-8"))
    assert_same_design(load_design(path), TailDesign.paper())


# --------------------------------------------------------------------------- dumping
def test_dump_of_paper_is_the_paper_file():
    assert dump_design(TailDesign.paper()) == PAPER_TEXT
    assert TailDesign.paper().to_toml() == PAPER_TEXT


def test_dump_of_paper_loads_to_the_paper_file_values():
    from_dump = loads_design(dump_design(TailDesign.paper()))
    assert_same_design(from_dump, load_design(PAPER_TOML))
    assert tomllib.loads(dump_design(TailDesign.paper())) == tomllib.loads(PAPER_TEXT)


@pytest.mark.parametrize("make", [TailDesign.paper, three_segment_design], ids=["paper", "3seg"])
def test_round_trip(make, tmp_path):
    design = make()
    text = dump_design(design, tmp_path / "out.toml")
    loaded = load_design(tmp_path / "out.toml")
    assert_same_design(loaded, design)
    assert loaded == design  # the dump picks decimals that convert back exactly
    assert dump_design(loaded) == text


def test_dump_layout_of_three_segment_design():
    text = dump_design(three_segment_design())
    doc = tomllib.loads(text)
    assert list(doc) == [
        "name",
        "gravity_m_s2",
        "joint_limit_deg",
        "geometry",
        "springs",
        "masses",
        "segments",
    ]
    assert list(doc["springs"]) == [
        "radius_mm",
        "joint_offset_mm",
        "disk_offset_mm",
        "rest_length_mm",
    ]
    segs = doc["segments"]
    assert "disk_g" not in segs[0] and segs[1]["disk_g"] == 42.1 and segs[2]["disk_g"] == 0.0
    assert list(segs[1]) == [
        "subsegments",
        "spring_stiffness_N_per_m",
        "spring_preload_N",
        "cable_angles_deg",
        "disk_g",
    ]
    assert segs[0]["cable_angles_deg"] == [-45.0, 77.7, 200.123456789]
    assert segs[1]["cable_angles_deg"] == [370.5, 15.25]
    assert doc["joint_limit_deg"] == 41.5 and doc["masses"]["disk_com_offset_mm"] == -1.1
    assert doc["geometry"]["hole_radius_mm"] == 30.1  # no float noise like 30.099999999999998
    assert isinstance(segs[0]["subsegments"], int)


@pytest.mark.parametrize(
    "name",
    [
        'quote " and backslash \\',
        "line\nbreak\ttab\r",
        "del \x7f bell \x07 nul \x00",
        "ünïcødé – 尾巴 🐍",
        "separators \u2028 \u2029 \x85",
        "",
        "'single' '''",
    ],
)
def test_name_escaping_round_trips(name):
    design = TailDesign.paper().replace(name=name)
    text = dump_design(design)
    assert len(text.splitlines()[0].split("=", 1)) == 2
    assert text.splitlines()[0].startswith('name = "')
    assert tomllib.loads(text)["name"] == name
    assert loads_design(text).name == name
    assert loads_design(text.encode("utf-8")).name == name


def test_dump_rejects_lone_surrogate_and_non_designs():
    with pytest.raises(DesignError, match="surrogate"):
        dump_design(TailDesign.paper().replace(name="bad \ud800"))
    with pytest.raises(TypeError):
        dump_design({"name": "not a design"})  # type: ignore[arg-type]


def test_dump_writes_file_atomically(tmp_path):
    path = tmp_path / "tail.toml"
    path.write_text("old contents\n", encoding="utf-8")
    text = dump_design(TailDesign.paper(), path)
    assert path.read_text(encoding="utf-8") == text == PAPER_TEXT
    assert sorted(p.name for p in tmp_path.iterdir()) == ["tail.toml"]  # no temp file left


@pytest.mark.skipif(sys.platform == "win32", reason="POSIX permissions")
def test_dump_new_file_respects_umask(tmp_path):
    umask = os.umask(0o022)
    os.umask(umask)
    path = tmp_path / "new.toml"
    dump_design(TailDesign.paper(), path)
    assert path.stat().st_mode & 0o777 == 0o666 & ~umask


def test_dump_into_missing_directory_fails_cleanly(tmp_path):
    path = tmp_path / "no" / "such" / "dir" / "tail.toml"
    with pytest.raises(OSError):
        dump_design(TailDesign.paper(), path)
    assert not path.exists() and list(tmp_path.iterdir()) == []


def test_failed_replace_keeps_old_file_and_leaves_no_temp(tmp_path, monkeypatch):
    path = tmp_path / "tail.toml"
    path.write_text("old contents\n", encoding="utf-8")

    def broken_replace(src, dst):
        raise OSError("disk full")

    monkeypatch.setattr(os, "replace", broken_replace)
    with pytest.raises(OSError, match="disk full"):
        dump_design(TailDesign.paper(), path)
    assert path.read_text(encoding="utf-8") == "old contents\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["tail.toml"]


# --------------------------------------------------------------------------- bad files
BAD_FILES = [
    # id, file text, substrings the message must contain
    (
        "unknown-top-level",
        'colour = "red"\n' + PAPER_TEXT,
        ["unknown key colour", "allowed keys", "joint_limit_deg"],
    ),
    (
        "unknown-table",
        sub("[springs]", "[sprigs]"),
        ["unknown key sprigs", "did you mean springs?"],
    ),
    (
        "misspelt-geometry-key",
        sub("disk_to_joint_mm = 40.0", "disk_to_joint_m = 40.0"),
        ["geometry.disk_to_joint_m ", "did you mean disk_to_joint_mm?", "hole_radius_mm"],
    ),
    (
        "unknown-segment-key",
        sub("subsegments = 3", "subsegments = 3\nsubsegmentz = 2"),
        ["segments[1].subsegmentz", "did you mean subsegments?"],
    ),
    (
        "string-length",
        sub("hole_radius_mm = 34.0", 'hole_radius_mm = "34"'),
        ["geometry.hole_radius_mm", '"34"', "mm", "a string"],
    ),
    (
        "bool-number",
        sub("joint_center_g = 10.91", "joint_center_g = true"),
        ["masses.joint_center_g", "true", " g ", "a boolean"],
    ),
    (
        "date-number",
        sub("gravity_m_s2 = 9.81", "gravity_m_s2 = 1979-05-27"),
        ["gravity_m_s2", "1979-05-27", "m/s^2", "a date"],
    ),
    (
        "negative-mass",
        sub("disk_g = 58.3", "disk_g = -1.5"),
        ["masses.disk_g", "-1.5", " g", ">= 0"],
    ),
    (
        "zero-length",
        sub("disk_to_joint_mm = 40.0", "disk_to_joint_mm = 0.0"),
        ["geometry.disk_to_joint_mm", "0.0", "mm", "> 0"],
    ),
    (
        "zero-rest-length",
        sub("rest_length_mm = 25.4", "rest_length_mm = 0"),
        ["springs.rest_length_mm", "= 0 mm", "> 0"],
    ),
    (
        "negative-offset",
        sub("joint_offset_mm = 5.77", "joint_offset_mm = -0.1"),
        ["springs.joint_offset_mm", "-0.1", "mm", ">= 0"],
    ),
    (
        "zero-stiffness",
        sub("spring_stiffness_N_per_m = 2500.0", "spring_stiffness_N_per_m = 0"),
        ["segments[2].spring_stiffness_N_per_m", "= 0 N/m", "> 0"],
    ),
    (
        "negative-stiffness",
        sub("spring_stiffness_N_per_m = 7500.0", "spring_stiffness_N_per_m = -7500.0"),
        ["segments[1].spring_stiffness_N_per_m", "-7500.0", "N/m", "> 0"],
    ),
    (
        "zero-subsegments",
        sub("subsegments = 3", "subsegments = 0"),
        ["segments[1].subsegments", "= 0", ">= 1"],
    ),
    (
        "fractional-subsegments",
        sub("subsegments = 3", "subsegments = 2.5"),
        ["segments[1].subsegments", "2.5", "whole number"],
    ),
    (
        "string-subsegments",
        sub("subsegments = 3", 'subsegments = "3"'),
        ["segments[1].subsegments", '"3"', "an integer"],
    ),
    (
        "duplicate-angles",
        sub("cable_angles_deg = [0.0, 120.0, 240.0]", "cable_angles_deg = [0.0, 360.0, 240.0]"),
        ["segments[1].cable_angles_deg", "cables 1", "and 2", "360.0 deg", "modulo 360"],
    ),
    (
        "duplicate-angles-negative",
        sub("cable_angles_deg = [180.0, 300.0, 60.0]", "cable_angles_deg = [180.0, 300.0, -60]"),
        ["segments[2].cable_angles_deg", "cables 2", "and 3", "-60 deg"],
    ),
    (
        "empty-cables",
        sub("cable_angles_deg = [0.0, 120.0, 240.0]", "cable_angles_deg = []"),
        ["segments[1].cable_angles_deg = []", "at least one cable"],
    ),
    (
        "string-cable",
        sub("[0.0, 120.0, 240.0]", '[0.0, "120", 240.0]'),
        ["segments[1].cable_angles_deg[2]", '"120"', "deg"],
    ),
    (
        "nan-cable",
        sub("[0.0, 120.0, 240.0]", "[0.0, nan, 240.0]"),
        ["segments[1].cable_angles_deg[2]", "nan", "deg", "finite"],
    ),
    (
        "table-for-cables",
        sub("[0.0, 120.0, 240.0]", "{ a = 1.0 }"),
        ["segments[1].cable_angles_deg", "{a = 1.0}", "array", "got a table"],
    ),
    (
        "number-for-cables",
        sub("[0.0, 120.0, 240.0]", "0.0"),
        ["segments[1].cable_angles_deg = 0.0", "array of numbers in deg"],
    ),
    (
        "joint-limit-0",
        sub("joint_limit_deg = 35.0", "joint_limit_deg = 0"),
        ["joint_limit_deg = 0 deg", "between 0 and 90"],
    ),
    (
        "joint-limit-90",
        sub("joint_limit_deg = 35.0", "joint_limit_deg = 90.0"),
        ["joint_limit_deg = 90.0 deg", "between 0 and 90"],
    ),
    (
        "joint-limit-120",
        sub("joint_limit_deg = 35.0", "joint_limit_deg = 120"),
        ["joint_limit_deg = 120 deg", "between 0 and 90"],
    ),
    (
        "nan-length",
        sub("hole_radius_mm = 34.0", "hole_radius_mm = nan"),
        ["geometry.hole_radius_mm = nan mm", "finite"],
    ),
    (
        "inf-preload",
        sub("spring_preload_N = 0.0", "spring_preload_N = inf"),
        ["segments[1].spring_preload_N = inf N", "finite"],
    ),
    (
        "minus-inf-com",
        sub("tip_com_offset_mm = 8.45", "tip_com_offset_mm = -inf"),
        ["masses.tip_com_offset_mm = -inf mm", "finite"],
    ),
    (
        "overflowing-float",
        sub("tip_disk_g = 44.35", "tip_disk_g = 1e400"),
        ["masses.tip_disk_g = inf g", "finite"],
    ),
    (
        "huge-integer",
        sub("tip_disk_g = 44.35", "tip_disk_g = " + "9" * 400),
        ["masses.tip_disk_g", "400 digits", " g", "too large"],
    ),
    (
        "negative-gravity",
        sub("gravity_m_s2 = 9.81", "gravity_m_s2 = -9.81"),
        ["gravity_m_s2 = -9.81 m/s^2", ">= 0"],
    ),
    (
        "name-not-string",
        sub('name = "Rone & Ben-Tzvi two-segment tail"', "name = 42"),
        ["name = 42", "must be a string"],
    ),
    (
        "missing-key",
        without_line("hole_radius_mm"),
        ["missing required key geometry.hole_radius_mm", "in mm", "0.1 to 1000 mm"],
    ),
    (
        "missing-stiffness",
        sub("spring_stiffness_N_per_m = 2500.0\n", ""),
        ["missing required key segments[2].spring_stiffness_N_per_m", "N/m"],
    ),
    (
        "missing-cables",
        sub("cable_angles_deg = [0.0, 120.0, 240.0]\n", ""),
        ["missing required key segments[1].cable_angles_deg", "deg"],
    ),
    (
        "missing-table",
        sub("[masses]\n", "[masses_x]\n")
        .replace("[masses_x]\n", "", 1)
        .replace("disk_g = 58.3\ntip_disk_g = 44.35\njoint_center_g = 10.91\n", "", 1)
        .replace("disk_com_offset_mm = 0.0     # from the disk center toward the base\n", "", 1)
        .replace("tip_com_offset_mm = 8.45\n", "", 1),
        ["missing required table [masses]", "disk_g"],
    ),
    (
        "geometry-not-table",
        "geometry = 5\n"
        + PAPER_TEXT.replace(
            "[geometry]\ndisk_to_joint_mm = 40.0\njoint_to_disk_mm = 40.0\nhole_radius_mm = 34.0\n",
            "",
        ),
        ["geometry = 5", "must be a table [geometry]", "an integer"],
    ),
    ("segments-as-table", segments_as_table(), ["segments = {", "array of tables", "[[segments]]"]),
    (
        "segments-empty",
        PAPER_TEXT[: PAPER_TEXT.index("[[segments]]")].replace(
            "joint_limit_deg = 35.0\n", "joint_limit_deg = 35.0\nsegments = []\n"
        ),
        ["segments = []", "at least one segment"],
    ),
    (
        "segments-not-tables",
        PAPER_TEXT[: PAPER_TEXT.index("[[segments]]")].replace(
            "joint_limit_deg = 35.0\n", "joint_limit_deg = 35.0\nsegments = [1, 2]\n"
        ),
        ["segments[1] = 1", "must be a table"],
    ),
    (
        "no-segments",
        PAPER_TEXT[: PAPER_TEXT.index("[[segments]]")],
        ["missing required array of tables [[segments]]"],
    ),
    (
        "spring-radius-equals-hole",
        sub("radius_mm = 5.94", "radius_mm = 34.0"),
        ["springs.radius_mm = 34.0 mm", "smaller than geometry.hole_radius_mm = 34.0 mm"],
    ),
    (
        "spring-radius-above-hole",
        sub("radius_mm = 5.94", "radius_mm = 50"),
        ["springs.radius_mm = 50 mm", "geometry.hole_radius_mm"],
    ),
    (
        "anchors-coincide",
        sub("joint_offset_mm = 5.77", "joint_offset_mm = 35.23"),
        [
            "springs.disk_offset_mm + springs.joint_offset_mm",
            "geometry.disk_to_joint_mm",
            "coincide",
        ],
    ),
    (
        "invalid-toml",
        sub("joint_limit_deg = 35.0", "joint_limit_deg = "),
        ["design.toml", "not valid TOML", "line 3"],
    ),
    (
        "duplicate-key",
        sub("joint_limit_deg = 35.0", "joint_limit_deg = 35.0\nname = 'x'"),
        ["design.toml", "not valid TOML"],
    ),
    ("deep-nesting", "x = " + "[" * 5000, ["design.toml", "not valid TOML"]),
    # realistic ranges and unit slips
    (
        "metres-in-mm-key",
        sub("hole_radius_mm = 34.0", "hole_radius_mm = 0.034"),
        [
            "geometry.hole_radius_mm = 0.034 mm",
            "realistic range 0.1 to 1000 mm",
            "did you give m?",
            "0.034 m = 34 mm",
        ],
    ),
    (
        "length-too-long",
        sub("joint_to_disk_mm = 40.0", "joint_to_disk_mm = 40000"),
        ["geometry.joint_to_disk_mm = 40000 mm", "realistic range 0.1 to 1000 mm"],
    ),
    (
        "mass-too-large",
        sub("tip_disk_g = 44.35", "tip_disk_g = 44350"),
        ["masses.tip_disk_g = 44350 g", "0 to 10000 g"],
    ),
    (
        "stiffness-too-large",
        sub("spring_stiffness_N_per_m = 7500.0", "spring_stiffness_N_per_m = 7.5e12"),
        ["segments[1].spring_stiffness_N_per_m = 7500000000000.0 N/m", "<= 1e9 N/m"],
    ),
    (
        "gravity-in-cm",
        sub("gravity_m_s2 = 9.81", "gravity_m_s2 = 981"),
        ["gravity_m_s2 = 981 m/s^2", "0 to 100 m/s^2"],
    ),
    (
        "angle-beyond-two-turns",
        sub("[0.0, 120.0, 240.0]", "[0.0, 120.0, 7240.0]"),
        ["segments[1].cable_angles_deg[3] = 7240.0 deg", "-720 to 720 deg"],
    ),
    (
        "too-many-subsegments",
        sub("subsegments = 3", "subsegments = 300"),
        ["segments[1].subsegments = 300", "1 to 200"],
    ),
    (
        "too-many-cables",
        sub("[0.0, 120.0, 240.0]", "[" + ", ".join(str(5.0 * k) for k in range(40)) + "]"),
        ["segments[1].cable_angles_deg: 40 cables", "at most 36"],
    ),
    (
        "metre-key-with-mm-value",
        sub("disk_to_joint_mm = 40.0", "disk_to_joint_m = 40.0"),
        [
            "unknown key geometry.disk_to_joint_m",
            "did you mean disk_to_joint_mm?",
            "40.0 m = 40000 mm is outside",
            "write disk_to_joint_mm = 40.0 if you meant 40.0 mm",
        ],
    ),
    (
        "metre-key-with-metre-value",
        sub("disk_to_joint_mm = 40.0", "disk_to_joint_m = 0.04"),
        ["unknown key geometry.disk_to_joint_m", "write disk_to_joint_mm = 40 for 0.04 m"],
    ),
    (
        "kg-key",
        sub("joint_center_g = 10.91", "joint_center_kg = 0.01091"),
        ["unknown key masses.joint_center_kg", "write joint_center_g = 10.91 for 0.01091 kg"],
    ),
    (
        "rad-key",
        sub("joint_limit_deg = 35.0", "joint_limit_rad = 0.6108652381980153"),
        ["unknown key joint_limit_rad", "did you mean joint_limit_deg?", "write joint_limit_deg"],
    ),
    (
        "N-per-mm-key",
        sub("spring_stiffness_N_per_m = 2500.0", "spring_stiffness_N_per_mm = 2.5"),
        [
            "segments[2].spring_stiffness_N_per_mm",
            "write spring_stiffness_N_per_m = 2500 for 2.5 N/mm",
        ],
    ),
    (
        "number-with-unit-in-a-string",
        sub("rest_length_mm = 25.4", 'rest_length_mm = "25.4 mm"'),
        ['springs.rest_length_mm = "25.4 mm"', "without quotes", "rest_length_mm = 25.4"],
    ),
    (
        "segments-single-brackets",
        PAPER_TEXT.replace("[[segments]]", "[segments]"),
        ["not valid TOML", "write [[segments]] (double brackets)"],
    ),
    # geometry that cannot be built
    (
        "anchors-cross",
        sub("joint_offset_mm = 5.77", "joint_offset_mm = 36.0"),
        [
            "springs.disk_offset_mm + springs.joint_offset_mm = 40.77 mm",
            "exceeds geometry.disk_to_joint_mm = 40.0 mm",
            "anchors cross",
        ],
    ),
    (
        "spring-shrinks-to-nothing",
        sub("joint_offset_mm = 5.77", "joint_offset_mm = 0.0").replace(
            "disk_offset_mm = 4.77", "disk_offset_mm = 39.8"
        ),
        [
            "springs.radius_mm = 5.94 mm",
            "a beta spring would shrink to",
            "within joint_limit_deg",
            "longer than 0.1 mm",
        ],
    ),
    (
        "disks-meet-at-the-limit",
        sub("joint_limit_deg = 35.0", "joint_limit_deg = 80.0").replace(
            "hole_radius_mm = 34.0", "hole_radius_mm = 45.0"
        ),
        [
            "geometry.hole_radius_mm = 45.0 mm",
            "joint_limit_deg = 80 deg",
            "neighbouring disks would meet",
            # by hand: cos(phi) = cos(80 deg)^2 = 0.030154, (40 + 40 cos(phi) - 0.1) / sin(phi)
            "below 41.12 mm",
        ],
    ),
    ("too-many-digits", "x = " + "1" * 5000 + "\n" + PAPER_TEXT, ["design.toml", "TOML"]),
]


@pytest.mark.parametrize(
    ("text", "expected"), [c[1:] for c in BAD_FILES], ids=[c[0] for c in BAD_FILES]
)
def test_bad_file_raises_one_line_design_error(tmp_path, text, expected):
    path = write(tmp_path, text)
    with pytest.raises(DesignError) as info:
        load_design(path)
    message = str(info.value)
    assert_one_line(message)
    for part in expected:
        assert part in message, (part, message)


def test_invalid_utf8(tmp_path):
    path = tmp_path / "latin1.toml"
    path.write_bytes(PAPER_TEXT.replace("Rone", "R\xf6ne").encode("latin-1"))
    with pytest.raises(DesignError, match="not valid UTF-8") as info:
        load_design(path)
    assert_one_line(str(info.value))
    assert "latin1.toml" in str(info.value)


def test_nonexistent_path(tmp_path):
    path = tmp_path / "missing.toml"
    with pytest.raises(DesignError, match="not found") as info:
        load_design(path)
    assert_one_line(str(info.value))
    assert str(path) in str(info.value)


def test_directory_path(tmp_path):
    with pytest.raises(DesignError, match="is a directory") as info:
        load_design(tmp_path)
    assert_one_line(str(info.value))
    assert str(tmp_path) in str(info.value)


def test_path_with_newline_is_shown_on_one_line(tmp_path):
    path = tmp_path / "two\nlines.toml"
    with pytest.raises(DesignError, match="not found") as info:
        load_design(path)
    assert_one_line(str(info.value))
    assert "two\\nlines.toml" in str(info.value)


@pytest.mark.skipif(
    sys.platform == "win32" or os.geteuid() == 0,
    reason="needs POSIX permissions and a non-root user",
)
def test_unreadable_file(tmp_path):
    path = write(tmp_path, PAPER_TEXT)
    path.chmod(0)
    try:
        with pytest.raises(DesignError, match="cannot be read"):
            load_design(path)
    finally:
        path.chmod(0o644)


def test_unknown_key_with_odd_characters_stays_on_one_line(tmp_path):
    path = write(tmp_path, '"bad\\nkey" = 1\n' + PAPER_TEXT)
    with pytest.raises(DesignError, match="unknown key") as info:
        load_design(path)
    assert_one_line(str(info.value))
    assert '"bad\\nkey"' in str(info.value)


def test_non_path_argument_is_a_type_error():
    with pytest.raises(TypeError):
        load_design(3.5)  # type: ignore[arg-type]


# --------------------------------------------------------------------------- robustness
TOKENS = [
    "0",
    "-1",
    "2.5",
    "nan",
    "inf",
    "-inf",
    "1e400",
    "9" * 30,
    "true",
    '"x"',
    "[]",
    "{}",
    "[1, 2]",
    "[[1]]",
    "{ a = 1 }",
    "1979-05-27",
    "07:32:00",
    "'''",
    '"',
    "[",
    "=",
    "[geometry]",
    "[[segments]]",
    "0x10",
    "1_000",
    "\\u0000",
    "#",
    "",
]


def mutate(rng: random.Random, text: str) -> str:
    lines = text.split("\n")
    i = rng.randrange(len(lines))
    op = rng.randrange(7)
    line = lines[i]
    if op == 0:
        del lines[i]
    elif op == 1:
        lines.insert(i, line)
    elif op == 2 and "=" in line:
        key = line.split("=", 1)[0]
        lines[i] = f"{key}= {rng.choice(TOKENS)}"
    elif op == 3:
        pos = rng.randrange(len(line) + 1)
        lines[i] = line[:pos] + rng.choice(TOKENS + [chr(rng.randrange(1, 0x3000))]) + line[pos:]
    elif op == 4 and line:
        pos = rng.randrange(len(line))
        lines[i] = line[:pos] + line[pos + 1 :]
    elif op == 5:
        lines[i] = "".join(chr(rng.randrange(32, 127)) for _ in range(rng.randrange(20)))
    else:
        key = rng.choice(["name", "x", "segments", "geometry", "disk_g", "subsegments"])
        lines.insert(i, f"{key} = {rng.choice(TOKENS)}")
    return "\n".join(lines)


def random_bytes(rng: random.Random) -> bytes:
    n = rng.randrange(0, 300)
    if rng.random() < 0.5:
        return bytes(rng.randrange(256) for _ in range(n))
    alphabet = b"abcdegs_=[]{}\"'.,-+0123456789 \n#\\\x00\xff"
    return bytes(rng.choice(alphabet) for _ in range(n))


def check_loads_or_design_error(data: bytes | str) -> TailDesign | None:
    try:
        design = loads_design(data, source="fuzz.toml")
    except DesignError as exc:
        assert_one_line(str(exc))
        return None
    assert isinstance(design, TailDesign)
    assert loads_design(dump_design(design)) == design
    return design


def test_fuzz_random_bytes_only_raise_design_error():
    rng = random.Random(0)
    for _ in range(300):
        check_loads_or_design_error(random_bytes(rng))


def test_fuzz_mutated_paper_only_raises_design_error():
    rng = random.Random(0)
    loaded = 0
    for _ in range(400):
        text = PAPER_TEXT
        for _ in range(rng.randrange(1, 3)):
            text = mutate(rng, text)
        if check_loads_or_design_error(text.encode("utf-8", "surrogatepass")) is not None:
            loaded += 1
    assert 0 < loaded < 400  # both outcomes were exercised


def test_fuzz_through_files(tmp_path):
    rng = random.Random(0)
    path = tmp_path / "fuzz.toml"
    for _ in range(50):
        path.write_bytes(random_bytes(rng))
        try:
            assert isinstance(load_design(path), TailDesign)
        except DesignError as exc:
            assert_one_line(str(exc))


def test_round_trip_is_exact_for_awkward_floats():
    """Some SI floats are the image of no short decimal under the mm or deg conversion
    (0.030632812500000002 kg, 4.702791534208636 rad); the dump writes a longer decimal
    that loads back to exactly the same float."""
    design = TailDesign.paper().replace(
        tip_disk_mass_kg=0.030632812500000002,
        segments=(Segment(3, (4.702791534208636, 1.0), 7500.0),),
    )
    text = dump_design(design)
    assert "tip_disk_g = 30.632812500000002" in text
    assert loads_design(text) == design
    # the decimal as written is what is converted: 30.1 mm is exactly 0.0301 m
    assert loads_design(sub("hole_radius_mm = 34.0", "hole_radius_mm = 30.1")).hole_radius_m == (
        0.0301
    )


# --------------------------------------------------------------------------- [dynamics]
def test_dynamics_table_round_trips_and_is_checked():
    from serpentail.design.dynamics import DynamicsParameters
    from serpentail.errors import DesignError

    par = DynamicsParameters(
        timestep_s=5e-4,
        joint_damping_Nms_per_rad=0.01,
        joint_friction_Nm=0.002,
        cable_time_constant_s=0.003,
        cable_impedance=0.999,
        disk_inertia_radius_m=0.0301,
    )
    design = TailDesign.paper().replace(dynamics=par)
    text = design.to_toml()
    assert "[dynamics]" in text and "disk_inertia_radius_mm = 30.1" in text
    again = loads_design(text)
    assert again == design and again.dynamics == par
    assert "[dynamics]" not in TailDesign.paper().to_toml()  # optional: only when given
    partial = loads_design(PAPER_TEXT + "\n[dynamics]\njoint_damping_Nms_per_rad = 0.02\n")
    assert partial.dynamics == DynamicsParameters(joint_damping_Nms_per_rad=0.02)
    for bad, words in (
        ("joint_damping_Nms = 0.1", "did you mean joint_damping_Nms_per_rad"),
        ("timestep_ms = -1.0", "dynamics.timestep_ms"),
        ("cable_impedance = 1.0", "strictly between 0 and 1"),
        ('joint_friction_Nm = "0.1"', "must be a number"),
    ):
        with pytest.raises(DesignError, match=words):
            loads_design(PAPER_TEXT + f"\n[dynamics]\n{bad}\n")
