"""Bad robot files and mapping files: one ModelError naming what is wrong (exit 2 on the CLI), never a traceback.

Each case edits the example biped (``examples/models/biped12.*``) in one place. Cases
in ``BROKEN`` were defects found in review (a bare Python error, i.e. a traceback on the
CLI, or a silently wrong robot); they are fixed and stay here as regression tests.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from bipedlab.cli.main import main
from bipedlab.exceptions import ConfigError, ModelError
from bipedlab.models import load_robot

EXAMPLES = Path(__file__).resolve().parents[2] / "examples" / "models"
URDF, MJCF, TOML = EXAMPLES / "biped12.urdf", EXAMPLES / "biped12.xml", EXAMPLES / "biped12.bipedlab.toml"

THIGH_MASS = '<mass value="2.5"/>'
THIGH_BOX = '<geometry><box size="0.07 0.07 0.3"/></geometry>'
WAIST_LIMIT = '<limit lower="-0.8" upper="0.8" effort="80" velocity="8"/><dynamics damping="0.1"/>'
WAIST_AXIS = '<axis xyz="0 0 1"/>'


def _file(tmp_path: Path, name: str, src: Path | None, old: str = "", new: str = "", *, text: str | None = None, toml: str | None = None) -> Path:
    """Write ``name`` (``src`` with ``old`` -> ``new`` once, or ``text``) and its mapping beside it."""
    if text is None:
        body = src.read_text()
        assert old in body, old
        text = body.replace(old, new, 1)
    path = tmp_path / name
    path.write_text(text)
    stem = path.name.rsplit(".", 1)[0]
    (tmp_path / f"{stem}.bipedlab.toml").write_text(TOML.read_text() if toml is None else toml)
    return path


def _toml(prepend: str = "", replace: tuple[str, str] | None = None) -> str:
    text = TOML.read_text()
    if replace is not None:
        assert replace[0] in text
        text = text.replace(*replace)
    return prepend + "\n" + text  # top-level keys must come before the first [table]


# name, source, old, new, mapping, message (regex)
WORKS = [
    ("empty", URDF, None, "", None, r"empty\.urdf: not valid XML"),
    ("notxml", URDF, None, "this is not xml", None, r"notxml\.urdf: not valid XML"),
    ("binary", URDF, None, "\x00\x01garbage", None, r"binary\.urdf: not valid XML"),
    ("wrongroot", URDF, None, "<sdf/>", None, r"the root element is <sdf>, expected <robot>"),
    ("mjcf_empty", MJCF, None, "", None, r"mjcf_empty\.xml: MuJoCo cannot compile it"),
    ("mjcf_notxml", MJCF, None, "not xml", None, r"mjcf_notxml\.xml: MuJoCo cannot compile it"),
    ("negmass", URDF, THIGH_MASS, '<mass value="-2.5"/>', None, r"link 'l_thigh': mass must be finite and > 0"),
    ("nanmass", URDF, THIGH_MASS, '<mass value="nan"/>', None, r"link 'l_thigh'"),
    ("textmass", URDF, THIGH_MASS, '<mass value="heavy"/>', None, r"link 'l_thigh':.*cannot read numbers from 'heavy'"),
    ("npd", URDF, 'ixx="0.0197708"', 'ixx="-0.0197708"', None, r"link 'l_thigh': inertia is not positive definite"),
    ("zeroaxis", URDF, WAIST_AXIS, '<axis xyz="0 0 0"/>', None, r"joint 'waist_yaw': axis must be a non-zero"),
    ("dupjoint", URDF, 'name="l_knee"', 'name="l_hip_pitch"', None, r"duplicate joint name\(s\): \['l_hip_pitch'\]"),
    ("floatingjoint", URDF, 'name="waist_yaw" type="revolute"', 'name="waist_yaw" type="floating"', None, r"joint 'waist_yaw': joint type 'floating' is not supported"),
    ("badlimits", URDF, 'lower="-0.8" upper="0.8"', 'lower="0.8" upper="-0.8"', None, r"joint 'waist_yaw': limits must be finite with lower < upper"),
    ("unknownparent", URDF, '<parent link="pelvis"/><child link="torso"/>', '<parent link="chest"/><child link="torso"/>', None, r"joint 'waist_yaw': link 'chest' does not exist"),
    ("negeffort", URDF, 'effort="80"', 'effort="-5"', None, r"joint 'waist_yaw': effort_limit must be finite and > 0"),
    ("mjcf_zeroaxis", MJCF, '<joint name="l_knee" axis="0 1 0"', '<joint name="l_knee" axis="0 0 0"', None, r"axis too small in joint .*'l_knee'"),
    ("mjcf_mesh", MJCF, '<geom type="box" size="0.075 0.125 0.06"/>', '<geom type="mesh" mesh="nowhere"/>', None, r"mjcf_mesh\.xml: MuJoCo cannot compile it"),
    ("badtoml", URDF, None, None, "this is = = not toml", r"badtoml\.bipedlab\.toml: not valid TOML"),
    ("badtrunk", URDF, None, None, _toml(replace=('trunk = "torso"', 'trunk = "chest"')), r"trunk link 'chest' does not exist"),
    ("badpose_name", URDF, None, None, _toml(replace=("l_knee = 0.4", "l_kne = 0.4")), r"nominal pose names unknown joint 'l_kne'"),
    ("badleg", URDF, None, None, _toml('legs = {left = ["nope"]}'), r"leg 'left' names unknown joint 'nope'"),
    ("badimu", URDF, None, None, _toml('imu = "nope"'), r"imu frame 'nope' does not exist"),
]

BROKEN = [  # review findings (bare Python errors or silent changes), fixed; the last field says what it was
    ("axis_noxyz", URDF, WAIST_AXIS, "<axis/>", None, r"joint 'waist_yaw'.*axis", "urdf_import._joint: <axis/> without xyz -> TypeError"),
    ("textlimit", URDF, 'lower="-0.8"', 'lower="low"', None, r"joint 'waist_yaw'.*low", "urdf_import._joint: float(lim.get('lower')) -> ValueError"),
    ("texteffort", URDF, 'effort="80"', 'effort="lots"', None, r"joint 'waist_yaw'.*lots", "urdf_import._joint: float(effort) -> ValueError"),
    ("textdamping", URDF, 'damping="0.1"', 'damping="x"', None, r"joint 'waist_yaw'.*damping", "urdf_import._joint: float(damping) -> ValueError"),
    ("mass_novalue", URDF, THIGH_MASS, "<mass/>", None, r"link 'l_thigh'.*mass", "urdf_import._inertial: <mass/> -> TypeError"),
    ("box_nosize", URDF, THIGH_BOX, "<geometry><box/></geometry>", None, r"link 'l_thigh'.*size", "urdf_import._geoms: <box/> -> TypeError"),
    ("duplink", URDF, '<link name="l_shank">', '<link name="l_thigh">', None, r"duplicate link name.*'l_thigh'", "urdf_import.read_urdf: dict of links hides the duplicate; message blames l_shank"),
    ("bad_halfsize", URDF, None, None, _toml(replace=("half_size = [0.09, 0.045]", "half_size = [0.09]")), r"foot 'l_sole'.*half_size", "validate_spec: hx, hy = foot.half_size -> ValueError"),
    ("bad_pose_value", URDF, None, None, _toml(replace=("l_knee = 0.4", 'l_knee = "bent"')), r"nominal.*'l_knee'", "mapping.apply_mapping: float(v) -> ValueError"),
    ("bad_root", URDF, None, None, _toml('root = "floting"'), r"root.*'floting'", "mapping.apply_mapping: RootType(...) -> ValueError"),
    ("feet_list", URDF, None, None, "feet = [1, 2]\n", r"feet", "mapping._feet: table.items() on a list -> AttributeError"),
    ("legs_number", URDF, None, None, _toml("legs = 3"), r"legs", "mapping.apply_mapping: legs.items() on an int -> AttributeError"),
]


def _make(tmp_path, case):
    name, src, old, new, toml = case[:5]
    fname = f"{name}{src.suffix}"
    if old is None and new is None:
        return _file(tmp_path, fname, src, text=src.read_text(), toml=toml)
    if old is None:
        return _file(tmp_path, fname, src, text=new, toml=toml)
    return _file(tmp_path, fname, src, old, new, toml=toml)


@pytest.mark.parametrize("case", WORKS, ids=[c[0] for c in WORKS])
def test_bad_file_is_a_model_error_naming_the_element(tmp_path, case):
    with pytest.raises(ModelError, match=case[5]):
        load_robot(_make(tmp_path, case))


@pytest.mark.parametrize("case", BROKEN, ids=[c[0] for c in BROKEN])
def test_bad_file_review_findings_fixed(tmp_path, case):
    with pytest.raises(ModelError, match=case[5]):
        load_robot(_make(tmp_path, case))


def test_zero_effort_is_not_silently_replaced(tmp_path):
    path = _file(tmp_path, "zeroeffort.urdf", URDF, 'effort="80"', 'effort="0"')
    try:
        spec = load_robot(path)
    except ModelError as exc:
        assert "waist_yaw" in str(exc)
        return
    assert spec.joint("waist_yaw").effort_limit != 100.0


@pytest.mark.parametrize("case", [c for c in WORKS if c[0] in ("notxml", "npd", "badtrunk", "mjcf_zeroaxis")], ids=lambda c: c[0])
def test_bad_file_on_the_cli_is_one_error_line_exit_2(tmp_path, capsys, case):
    path = _make(tmp_path, case)
    assert main(["show", str(path)]) == 2
    captured = capsys.readouterr()
    lines = captured.err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: "), captured.err
    assert "Traceback" not in captured.err + captured.out


BAD_MAPPING = """
trunk = "nosuchtrunk"
imu = "nosuchimu"
root = "flying"
trunks = 1
[feet.l_sole]
link = "nolink"
[feet.r_sole]
link = "alsonolink"
[legs]
left = ["a"]
[nominal_pose]
zzz = 0.1
[effort_limit]
qqq = 3
"""


def test_every_mapping_problem_in_one_error_block(tmp_path, capsys):
    path = _file(tmp_path, "biped12.urdf", URDF, text=URDF.read_text(), toml=BAD_MAPPING)
    with pytest.raises(ModelError) as info:
        load_robot(path)
    found = [str(e) for e in info.value.problems]
    expected = ["unknown key(s) ['trunks']", "trunk link 'nosuchtrunk'", "imu frame 'nosuchimu'", "root 'flying'", "'nolink'", "'alsonolink'",
                "leg 'left' names unknown joint 'a'", "nominal pose names unknown joint 'zzz'", "[effort_limit] names unknown joint 'qqq'"]
    assert len(found) == len(expected) and all(any(x in f for f in found) for x in expected), found
    assert main(["show", str(path)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err[0] == f"error: biped12.urdf: mapping: {len(expected)} problems:" and len(err) == 1 + len(expected)
    assert all(ln.startswith("  (") for ln in err[1:])


def _chain_urdf(path: Path, links: int) -> Path:
    body = ['<robot name="chain">']
    inertial = '<inertial><mass value="0.1"/><inertia ixx="1e-4" iyy="1e-4" izz="1e-4" ixy="0" ixz="0" iyz="0"/></inertial>'
    body += [f'<link name="l{i}">{inertial}</link>' for i in range(links)]
    body += [f'<joint name="j{i}" type="revolute"><parent link="l{i}"/><child link="l{i + 1}"/><origin xyz="0 0 0.01"/>'
             f'<axis xyz="0 1 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>' for i in range(links - 1)]
    path.write_text("\n".join(body + ["</robot>"]))
    return path


def test_a_long_name_list_is_cut_with_a_count(tmp_path, capsys):
    path = _chain_urdf(tmp_path / "chain.urdf", 1000)  # within the bound: refused because it has no feet
    assert main(["show", str(path)]) == 2
    err = capsys.readouterr().err.strip()
    assert "cannot tell which link is the left foot" in err and "l11, ... and 988 more" in err and "l12," not in err
    assert len(err) < 600


def test_robot_file_bounds_name_the_bound_and_how_to_lift_it(tmp_path, monkeypatch):
    path = _chain_urdf(tmp_path / "chain.urdf", 30)
    monkeypatch.setenv("BIPEDLAB_ROBOT_MAX_LINKS", "20")
    with pytest.raises(ModelError, match=r"30 links, more than the bound ROBOT_MAX_LINKS = 20 \(set BIPEDLAB_ROBOT_MAX_LINKS to lift it\)"):
        load_robot(path)
    monkeypatch.setenv("BIPEDLAB_ROBOT_MAX_LINKS", "40")
    with pytest.raises(ModelError, match="cannot tell which link"):  # lifted: read (and refused for its missing feet)
        load_robot(path)
    monkeypatch.setenv("BIPEDLAB_ROBOT_FILE_MAX_BYTES", "100")
    with pytest.raises(ModelError, match=r"bytes, more than the bound ROBOT_FILE_MAX_BYTES = 100"):
        load_robot(path)
    monkeypatch.setenv("BIPEDLAB_ROBOT_FILE_MAX_BYTES", "many")
    with pytest.raises(ConfigError, match="BIPEDLAB_ROBOT_FILE_MAX_BYTES"):
        load_robot(path)
    monkeypatch.delenv("BIPEDLAB_ROBOT_FILE_MAX_BYTES")
    monkeypatch.delenv("BIPEDLAB_ROBOT_MAX_LINKS")
    big = _chain_urdf(tmp_path / "big.urdf", 1001)
    with pytest.raises(ModelError, match="1001 links, more than the bound ROBOT_MAX_LINKS = 1000"):
        load_robot(big)
