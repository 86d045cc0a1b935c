"""Hand-ins as hostile input: bounded, never a student's name as a path, durable before acknowledged."""

from __future__ import annotations

import io
import os

import pytest

from grader.service import uploads
from grader.service.models import AuditEvent, Submission
from grader.service.settings import Settings

from servicebench import notebook_bytes, stripped_notebook, with_settings


def queued(bench) -> list[Submission]:
    with bench.factory() as db:
        return db.query(Submission).order_by(Submission.id).all()


def files_under(folder) -> list[str]:
    return sorted(str(p.relative_to(folder)) for p in folder.rglob("*") if p.is_file())


def test_a_notebook_is_on_disk_and_in_the_database_before_the_student_is_told(bench):
    ada = bench.sign_in("ada")
    response = ada.hand_in(("01_rigid_motion.ipynb", notebook_bytes()))
    assert response.status_code == 200 and "received as 01_rigid_motion, attempt 1, and queued" in response.text
    (sub,) = queued(bench)
    assert sub.state == "queued" and sub.attempt == 1 and sub.size == len(notebook_bytes())
    path = uploads.path_of(bench.course.uploads, sub.folder, sub.notebook)
    assert path.read_bytes() == notebook_bytes()
    with bench.factory() as db:
        assert db.query(AuditEvent).filter_by(action="hand_in").count() == 1


@pytest.mark.parametrize("name", ["../../x.ipynb", "/etc/passwd.ipynb", "..\\..\\01_rigid_motion.ipynb",
                                  "01_rigid_motion.ipynb\x00.txt", "a/../../01_rigid_motion.ipynb"])
def test_the_students_file_name_never_becomes_a_path(bench, tmp_path, name):
    ada = bench.sign_in("ada")
    before = set(files_under(tmp_path))
    ada.hand_in((name, notebook_bytes()))
    made = set(files_under(tmp_path)) - before
    for path in made:  # whatever was kept is in uploads/<uuid>/<the course's name>.ipynb
        parts = path.split("/")
        assert parts[:2] == ["course", "uploads"] and len(parts) == 4 and parts[3] == "01_rigid_motion.ipynb", path
        assert len(parts[2]) == 36
    assert not (tmp_path / "x.ipynb").exists() and not (bench.course.folder / "x.ipynb").exists()


@pytest.mark.parametrize("data,why", [
    (b"this is not JSON", "not valid JSON"),
    (b"", "the file is empty"),
    (b"\xff\xfe\x00garbage", "not UTF-8"),
    (b'{"cells": 3, "nbformat": 4}', "not a readable notebook"),
    (b"[1, 2, 3]", "not a readable notebook"),
])
def test_a_file_that_is_not_a_notebook_is_refused_and_costs_no_attempt(bench, data, why):
    ada = bench.sign_in("ada")
    response = ada.hand_in(("01_rigid_motion.ipynb", data))
    assert response.status_code == 400 and why in response.text, response.text
    assert queued(bench) == [] and files_under(bench.course.uploads) == []
    assert "Attempts left: <strong>5</strong>" in ada.client.get("/").text


def test_a_file_not_named_ipynb_or_not_of_the_course_is_refused(bench):
    ada = bench.sign_in("ada")
    assert "not a notebook" in ada.hand_in(("answers.py", b"print(1)")).text
    response = ada.hand_in(("my_notes.ipynb", stripped_notebook()))
    assert response.status_code == 400 and "not one of the course&#39;s notebooks" in response.text
    assert queued(bench) == [] and files_under(bench.course.uploads) == []


def test_a_notebook_without_metadata_is_known_by_its_file_name(bench):
    ada = bench.sign_in("ada")
    response = ada.hand_in(("03_explicit_jacobian (1).ipynb", stripped_notebook()))
    assert response.status_code == 200 and "received as 03_explicit_jacobian" in response.text
    assert [s.notebook for s in queued(bench)] == ["03_explicit_jacobian"]


def test_a_huge_upload_is_refused_before_it_is_read(bench):
    small = with_settings(bench, Settings(max_upload_bytes=64 * 1024, max_files=2))
    ada = small.sign_in("ada")
    response = ada.hand_in(("01_rigid_motion.ipynb", b" " * (3 * 64 * 1024 + 70 * 1024)))
    assert response.status_code == 413 and "larger than" in response.text
    assert queued(small) == [] and files_under(small.course.uploads) == []


def test_a_notebook_over_the_size_limit_is_refused(bench):
    small = with_settings(bench, Settings(max_upload_bytes=100 * 1024, max_files=6))
    ada = small.sign_in("ada")
    response = ada.hand_in(("01_rigid_motion.ipynb", b"{" + b" " * (150 * 1024) + b"}"))
    assert response.status_code == 400 and "larger than the limit of" in response.text
    assert queued(small) == [] and files_under(small.course.uploads) == []


def test_too_many_files_at_once_are_refused(bench):
    few = with_settings(bench, Settings(max_files=2))
    ada = few.sign_in("ada")
    response = ada.hand_in(*[("01_rigid_motion.ipynb", notebook_bytes())] * 3)
    assert response.status_code == 400 and "at most 2 notebook(s)" in response.text
    assert queued(few) == []


def test_several_notebooks_in_one_hand_in(bench):
    ada = bench.sign_in("ada")
    response = ada.hand_in(("01_rigid_motion.ipynb", notebook_bytes()),
                           ("02.ipynb", notebook_bytes("02_velocity_propagation")), ("x.txt", b"x"))
    assert response.status_code == 200
    assert [(s.notebook, s.attempt) for s in queued(bench)] == [("01_rigid_motion", 1), ("02_velocity_propagation", 1)]
    assert "x.txt</code>: not handed in" in response.text


def test_a_rejected_file_leaves_nothing_and_a_chunked_upload_is_refused(bench):
    ada = bench.sign_in("ada")

    def chunks():
        yield b"--x\r\n"

    response = ada.client.post("/submit", content=chunks(), headers={"content-type": "multipart/form-data; boundary=x"})
    assert response.status_code == 411
    assert files_under(bench.course.uploads) == []


def test_receive_keeps_a_file_only_with_a_server_made_name(tmp_path):
    got = uploads.receive(tmp_path, "../../../evil.ipynb", io.BytesIO(notebook_bytes()), max_bytes=10**7)
    assert isinstance(got, uploads.Received) and got.original_name == "../../../evil.ipynb"
    assert files_under(tmp_path) == [f"{got.folder}/01_rigid_motion.ipynb"]
    assert oct(os.stat(tmp_path / got.folder / "01_rigid_motion.ipynb").st_mode & 0o777) == "0o600"
