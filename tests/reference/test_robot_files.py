"""Robot files: load_robot / dump_robot round trips and every way a file can be wrong.

Each bad file is written as JSON *text* (so tokens like ``NaN``, ``true`` and duplicate keys reach
the parser as a student's or instructor's file would), and the error must be a RobotFileError
(a ValueError) whose message names the offending field and the value found.
"""

from __future__ import annotations

import copy
import json
import math
import re

import numpy as np
import pytest

from refcheck_helpers import random_robot, random_rotation
from reference import Robot, RobotFileError, dump_robot, load_robot


def good_mapping() -> dict:
    """A valid 3-joint robot file, as the mapping its JSON holds."""
    return {
        "name": "test-arm",
        "convention": "modified_dh",
        "joints": [
            {"type": "R", "alpha": 0.0, "a": 0.0, "d": 0.3, "theta": 0.0},
            {"type": "R", "alpha": 1.5707963267948966, "a": 0.1, "d": 0.0, "theta": -0.5},
            {"type": "P", "alpha": -1.5707963267948966, "a": 0.4, "d": 0.0, "theta": 0.25},
        ],
        "tool": [[1, 0, 0, 0.1], [0, 1, 0, 0], [0, 0, 1, 0.05], [0, 0, 0, 1]],
    }


def write(tmp_path, text: str | bytes, name: str = "robot.json"):
    path = tmp_path / name
    if isinstance(text, bytes):
        path.write_bytes(text)
    else:
        path.write_text(text, encoding="utf-8")
    return path


def load_error(tmp_path, text: str | bytes, name: str = "robot.json") -> str:
    """Write ``text``, load it, and return the RobotFileError's message (failing if none is raised).

    The file's path is replaced by ``<file>`` in the returned message: pytest's tmp_path holds the
    test's name (which holds field names), and a field must be named by the message itself.
    """
    path = write(tmp_path, text, name)
    with pytest.raises(RobotFileError) as info:
        load_robot(path)
    err = info.value
    assert isinstance(err, ValueError), "RobotFileError must be a ValueError"
    return str(err).replace(str(path), "<file>")


def mutated(change) -> str:
    data = copy.deepcopy(good_mapping())
    change(data)
    return json.dumps(data)


# --- valid files ----------------------------------------------------------------------------


def test_robot_file_error_is_a_value_error():
    assert issubclass(RobotFileError, ValueError)


def test_good_file_loads_with_its_values(tmp_path):
    robot = load_robot(write(tmp_path, json.dumps(good_mapping())))
    assert robot.name == "test-arm"
    assert robot.joint_types == "RRP"
    np.testing.assert_array_equal(
        robot.dh, [[0, 0, 0.3, 0], [math.pi / 2, 0.1, 0, -0.5], [-math.pi / 2, 0.4, 0, 0.25]]
    )
    np.testing.assert_array_equal(robot.tool[:3, 3], [0.1, 0, 0.05])
    assert robot.dh.dtype == np.float64 and robot.tool.dtype == np.float64


def test_optional_keys_have_defaults(tmp_path):
    data = good_mapping()
    del data["tool"], data["name"]
    robot = load_robot(write(tmp_path, json.dumps(data), "my-bot.json"))
    np.testing.assert_array_equal(robot.tool, np.eye(4))
    assert robot.name == "my-bot"  # the file's stem stands in for a missing name


def test_integers_are_numbers(tmp_path):
    robot = load_robot(write(tmp_path, mutated(lambda d: d["joints"][0].update(a=2, d=-1))))
    assert robot.dh[0, 1] == 2.0 and robot.dh[0, 2] == -1.0


def test_mapping_and_file_give_the_same_robot(tmp_path):
    data = good_mapping()
    from_file = load_robot(write(tmp_path, json.dumps(data), "test-arm.json"))
    assert load_robot(data) == from_file


def test_tool_within_rigid_tolerance_is_accepted(tmp_path):
    # 1e-9 is the curriculum's tolerance for "rigid"; 1e-11 off must pass, 1e-7 off must not.
    ok = mutated(lambda d: d["tool"][0].__setitem__(0, 1 + 1e-11))
    load_robot(write(tmp_path, ok))
    bad = mutated(lambda d: d["tool"][0].__setitem__(0, 1 + 1e-7))
    assert "tool" in load_error(tmp_path, bad)


@pytest.mark.parametrize("seed", range(12))
def test_dump_then_load_round_trips(tmp_path, seed):
    rng = np.random.default_rng(seed)
    dh, jt = random_robot(rng)
    tool = np.eye(4)
    if seed % 2:  # a tool or none
        tool[:3, :3] = random_rotation(rng)
        tool[:3, 3] = rng.uniform(-1, 1, 3)
    robot = Robot(f"robot-{seed}", dh, jt, tool)
    path = tmp_path / "out.json"
    dump_robot(robot, path)
    text = path.read_text(encoding="utf-8")
    data = json.loads(text)  # plain, standard JSON
    assert data["convention"] == "modified_dh"
    assert [j["type"] for j in data["joints"]] == list(jt)
    back = load_robot(path)
    assert back == robot
    # == compares exactly; check the parts too, so a broken __eq__ cannot hide a lossy dump
    assert back.name == robot.name and back.joint_types == jt
    np.testing.assert_array_equal(back.dh, dh)
    np.testing.assert_array_equal(back.tool, tool)
    # and a second round trip is byte-identical
    dump_robot(back, tmp_path / "again.json")
    assert (tmp_path / "again.json").read_text(encoding="utf-8") == text


# --- missing and unknown keys ---------------------------------------------------------------


@pytest.mark.parametrize("key", ["convention", "joints"])
def test_missing_top_level_key(tmp_path, key):
    msg = load_error(tmp_path, mutated(lambda d: d.pop(key)))
    assert key in msg and "missing" in msg


@pytest.mark.parametrize("key", ["type", "alpha", "a", "d", "theta"])
def test_missing_joint_key(tmp_path, key):
    msg = load_error(tmp_path, mutated(lambda d: d["joints"][2].pop(key)))
    assert f"joints[2].{key}" in msg and "missing" in msg


def test_unknown_top_level_key(tmp_path):
    msg = load_error(tmp_path, mutated(lambda d: d.update(colour="red")))
    assert "colour" in msg and "unknown" in msg


def test_unknown_joint_key(tmp_path):
    msg = load_error(tmp_path, mutated(lambda d: d["joints"][1].update(offset=0.1)))
    assert "joints[1].offset" in msg and "unknown" in msg


# --- wrong types and values -----------------------------------------------------------------


@pytest.mark.parametrize("field", ["alpha", "a", "d", "theta"])
def test_json_true_is_not_a_number(tmp_path, field):
    text = mutated(lambda d: d["joints"][1].update({field: True}))
    assert "true" in text  # really the JSON token
    msg = load_error(tmp_path, text)
    assert f"joints[1].{field}" in msg and "True" in msg


def test_json_false_is_not_a_number(tmp_path):
    msg = load_error(tmp_path, mutated(lambda d: d["joints"][0].update(theta=False)))
    assert "joints[0].theta" in msg and "False" in msg


def test_string_number_is_rejected(tmp_path):
    msg = load_error(tmp_path, mutated(lambda d: d["joints"][0].update(d="1.0")))
    assert "joints[0].d" in msg and "'1.0'" in msg


def test_null_number_is_rejected(tmp_path):
    msg = load_error(tmp_path, mutated(lambda d: d["joints"][2].update(a=None)))
    assert "joints[2].a" in msg and "None" in msg


def test_tool_entry_true_is_rejected(tmp_path):
    msg = load_error(tmp_path, mutated(lambda d: d["tool"][1].__setitem__(1, True)))
    assert "tool[1][1]" in msg and "True" in msg


def test_name_must_be_a_string(tmp_path):
    msg = load_error(tmp_path, mutated(lambda d: d.update(name=7)))
    assert "name" in msg and "7" in msg


def test_joint_type_x(tmp_path):
    msg = load_error(tmp_path, mutated(lambda d: d["joints"][2].update(type="X")))
    assert "joints[2].type" in msg and "'X'" in msg


@pytest.mark.parametrize("value", [1, "r", "RP", ["R"]])
def test_joint_type_other_values(tmp_path, value):
    msg = load_error(tmp_path, mutated(lambda d: d["joints"][0].update(type=value)))
    assert "joints[0].type" in msg and repr(value) in msg


@pytest.mark.parametrize("value", ["standard_dh", "Modified_DH", "", 1])
def test_convention_must_be_modified_dh(tmp_path, value):
    msg = load_error(tmp_path, mutated(lambda d: d.update(convention=value)))
    assert "convention" in msg and repr(value) in msg


def test_empty_joint_list(tmp_path):
    msg = load_error(tmp_path, mutated(lambda d: d.update(joints=[])))
    assert "joints" in msg and "empty" in msg


@pytest.mark.parametrize("value, kind", [({"type": "R"}, "object"), ("RRP", "string"), (3, "number")])
def test_joints_not_a_list(tmp_path, value, kind):
    msg = load_error(tmp_path, mutated(lambda d: d.update(joints=value)))
    assert "joints" in msg and kind in msg


def test_joint_not_an_object(tmp_path):
    msg = load_error(tmp_path, mutated(lambda d: d["joints"].__setitem__(1, [0, 0, 0, 0])))
    assert "joints[1]" in msg and "list" in msg


# --- non-finite numbers ---------------------------------------------------------------------


def test_overflowing_number_1e400(tmp_path):
    text = json.dumps(good_mapping()).replace('"a": 0.1', '"a": 1e400')
    assert "1e400" in text
    msg = load_error(tmp_path, text)
    assert "joints[1].a" in msg and "finite" in msg and "Infinity" in msg  # as JSON spells it


def test_overflowing_integer_literal(tmp_path):
    text = json.dumps(good_mapping()).replace('"a": 0.1', '"a": 1' + "0" * 400)
    msg = load_error(tmp_path, text)
    assert "joints[1].a" in msg and "finite" in msg


def test_overflowing_number_in_tool(tmp_path):
    text = json.dumps(good_mapping()).replace('"tool": [[1, 0, 0, 0.1]', '"tool": [[1, 0, 0, -1e400]')
    msg = load_error(tmp_path, text)
    assert "tool[0][3]" in msg and "finite" in msg


@pytest.mark.parametrize("token", ["NaN", "Infinity", "-Infinity"])
def test_non_finite_token_is_rejected(tmp_path, token):
    text = json.dumps(good_mapping()).replace('"theta": -0.5', f'"theta": {token}')
    assert token in text
    msg = load_error(tmp_path, text)
    assert token in msg


@pytest.mark.parametrize("token", ["NaN", "Infinity", "-Infinity"])
def test_non_finite_token_message_names_the_field(tmp_path, token):
    text = json.dumps(good_mapping()).replace('"theta": -0.5', f'"theta": {token}')
    msg = load_error(tmp_path, text)
    assert "joints[1].theta" in msg


@pytest.mark.parametrize("value", [math.nan, math.inf, -math.inf])
def test_non_finite_number_in_a_mapping(value):
    data = good_mapping()
    data["joints"][0]["alpha"] = value
    with pytest.raises(RobotFileError) as info:
        load_robot(data)
    assert "joints[0].alpha" in str(info.value) and "finite" in str(info.value)


# --- the tool -------------------------------------------------------------------------------


def test_tool_not_4x4(tmp_path):
    msg = load_error(tmp_path, mutated(lambda d: d.update(tool=[[1, 0, 0], [0, 1, 0], [0, 0, 1]])))
    assert "tool" in msg and "4x4" in msg


def test_tool_row_of_wrong_length(tmp_path):
    msg = load_error(tmp_path, mutated(lambda d: d["tool"].__setitem__(2, [0, 0, 1])))
    assert "tool[2]" in msg


def test_tool_not_a_list(tmp_path):
    msg = load_error(tmp_path, mutated(lambda d: d.update(tool="identity")))
    assert "tool" in msg and "'identity'" in msg


def test_tool_with_a_reflection(tmp_path):
    reflection = [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, -1, 0], [0, 0, 0, 1]]  # orthonormal, det -1
    msg = load_error(tmp_path, mutated(lambda d: d.update(tool=reflection)))
    assert "tool" in msg and "determinant" in msg and "-1" in msg


def test_tool_not_orthonormal(tmp_path):
    scaled = [[2, 0, 0, 0], [0, 1, 0, 0], [0, 0, 0.5, 0], [0, 0, 0, 1]]  # det +1, yet not a rotation
    msg = load_error(tmp_path, mutated(lambda d: d.update(tool=scaled)))
    assert "tool" in msg and "orthonormal" in msg


def test_tool_last_row_wrong(tmp_path):
    msg = load_error(tmp_path, mutated(lambda d: d["tool"].__setitem__(3, [0, 0, 0.5, 1])))
    assert "tool" in msg and "last row" in msg and "0.5" in msg


# --- not a robot file at all ----------------------------------------------------------------


def test_invalid_json_text(tmp_path):
    msg = load_error(tmp_path, '{"convention": "modified_dh", "joints": [', "broken.json")
    assert "not valid JSON" in msg and "<file>" in msg


def test_trailing_comma_is_invalid_json(tmp_path):
    msg = load_error(tmp_path, '{"convention": "modified_dh",}')
    assert "not valid JSON" in msg


def test_empty_file(tmp_path):
    msg = load_error(tmp_path, "", "empty.json")
    assert "not valid JSON" in msg and "<file>" in msg


def test_binary_file(tmp_path):
    msg = load_error(tmp_path, b"\x89PNG\r\n\x1a\n\x00\x00\x00\rIHDR\xff\xfe", "image.json")
    assert "<file>" in msg and "text" in msg


def test_binary_file_that_happens_to_be_utf8(tmp_path):
    msg = load_error(tmp_path, b"\x00\x01\x02\x03binary\x7f", "blob.json")
    assert "<file>" in msg and "not valid JSON" in msg


def test_missing_file(tmp_path):
    with pytest.raises(RobotFileError) as info:
        load_robot(tmp_path / "nowhere.json")
    assert "nowhere.json" in str(info.value)


@pytest.mark.parametrize("text, kind", [("[]", "list"), ('"robot"', "string"), ("3", "number"), ("null", "null")])
def test_top_level_not_an_object(tmp_path, text, kind):
    msg = load_error(tmp_path, text)
    assert "top level" in msg and kind in msg


def test_duplicate_top_level_key(tmp_path):
    text = json.dumps(good_mapping())[:-1] + ', "convention": "modified_dh"}'
    msg = load_error(tmp_path, text)
    assert "convention" in msg and "twice" in msg


def test_duplicate_joint_key(tmp_path):
    text = json.dumps(good_mapping()).replace('"d": 0.3,', '"d": 0.3, "d": 0.4,')
    assert text.count('"d": 0.') == 4
    msg = load_error(tmp_path, text)
    assert re.search(r"\bd\b", msg) and "twice" in msg  # names the key "d"


def test_duplicate_joint_key_message_names_the_joint(tmp_path):
    text = json.dumps(good_mapping()).replace('"d": 0.3,', '"d": 0.3, "d": 0.4,')
    assert "joints[0].d" in load_error(tmp_path, text)
