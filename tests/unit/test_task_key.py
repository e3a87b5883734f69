"""A study task's content key: what changes the computation changes the key, labels and an
absent guideway do not."""
from __future__ import annotations

import copy
from pathlib import Path

from monorail_exu.config.case import load_case
from monorail_exu.studies.tasks import task_key

CASES = Path(__file__).resolve().parents[2] / "cases"


def test_an_absent_guideway_keeps_the_key_it_had_before_the_key_existed():
    resolved = load_case(CASES / "chongqing_oor.yaml").resolved()
    assert resolved["track"]["guideway"] is None
    before = copy.deepcopy(resolved)
    del before["track"]["guideway"]
    assert task_key(resolved, 60.0, "time") == task_key(before, 60.0, "time")


def test_a_flexible_guideway_labels_and_speed_change_what_they_should():
    rigid = load_case(CASES / "chongqing_oor.yaml").resolved()
    flexible = load_case(CASES / "chongqing_guideway.yaml").resolved()
    assert flexible["track"]["guideway"] is not None
    base = task_key(rigid, 60.0, "time")
    with_beam = copy.deepcopy(rigid)
    with_beam["track"]["guideway"] = flexible["track"]["guideway"]
    assert task_key(with_beam, 60.0, "time") != base
    assert task_key(rigid, 50.0, "time") != base
    assert task_key(rigid, 60.0, "linear") != base
    relabelled = dict(rigid, name="another name", description="another description")
    assert task_key(relabelled, 60.0, "time") == base


def test_an_absent_train_keeps_the_key_it_had_before_trains_existed():
    """Without ``train``, neither the key nor a wheel defect's ``car: null`` nor the vehicle's coupler
    section enter the key (they compute nothing on one car); a train, or a defect on one car, does."""
    resolved = load_case(CASES / "chongqing_oor.yaml").resolved()
    assert resolved["train"] is None and resolved["wheels"]["out_of_round"][0]["car"] is None
    assert "coupler" in resolved["resolved_vehicle"]
    before = copy.deepcopy(resolved)
    del before["train"]
    del before["wheels"]["out_of_round"][0]["car"]
    del before["resolved_vehicle"]["coupler"]
    base = task_key(resolved, 60.0, "time")
    assert base == task_key(before, 60.0, "time")
    assert resolved["wheels"]["out_of_round"][0]["car"] is None and "coupler" in resolved["resolved_vehicle"]
    train = load_case(CASES / "chongqing_train6.yaml").resolved()
    with_train = dict(copy.deepcopy(resolved), train=train["train"])
    assert task_key(with_train, 60.0, "time") != base
    on_car = copy.deepcopy(with_train)
    on_car["wheels"]["out_of_round"][0]["car"] = 3
    assert task_key(on_car, 60.0, "time") != task_key(with_train, 60.0, "time")
    stiffer = copy.deepcopy(with_train)
    stiffer["resolved_vehicle"]["coupler"] = dict(stiffer["resolved_vehicle"]["coupler"], longitudinal_stiffness=1.0)
    assert task_key(stiffer, 60.0, "time") != task_key(with_train, 60.0, "time")
