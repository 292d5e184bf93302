"""The airframe registry agrees with the model files (no JSBSim needed: the XML is parsed)."""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path

import pytest

from fwland.core.errors import FwlandError
from fwland.sim.airframes import (
    AIRCRAFT_DIR_ENV,
    AIRFRAMES,
    aircraft_dir,
    contact_property,
    get_airframe,
    model_path,
)


def _contacts(name: str) -> list[tuple[str, str]]:
    root = ET.parse(model_path(name)).getroot()
    return [(c.get("name", ""), c.get("type", "")) for c in root.iter("contact")]


@pytest.mark.parametrize("name", tuple(AIRFRAMES))
def test_contact_names_and_wheels_match_the_model_file(name: str) -> None:
    af = get_airframe(name)
    contacts = _contacts(name)
    assert tuple(n for n, _ in contacts) == af.contact_names
    assert tuple(n for n, t in contacts if t == "BOGEY") == af.wheel_names


@pytest.mark.parametrize("name", tuple(AIRFRAMES))
def test_model_mass_and_geometry_match_the_registry(name: str) -> None:
    af = get_airframe(name)
    root = ET.parse(model_path(name)).getroot()
    assert root.get("name") == af.model_name
    assert float(root.findtext("mass_balance/emptywt", "nan")) == pytest.approx(af.mass_kg)
    assert float(root.findtext("metrics/wingspan", "nan")) == pytest.approx(af.span_m)
    assert float(root.findtext("metrics/wingarea", "nan")) == pytest.approx(af.wing_area_m2)
    assert float(root.findtext("metrics/chord", "nan")) == pytest.approx(af.chord_m)
    for engine in root.iter("engine"):
        assert (model_path(name).parent / "engine" / f"{engine.get('file')}.xml").is_file()
        for thruster in engine.iter("thruster"):
            assert (model_path(name).parent / "engine" / f"{thruster.get('file')}.xml").is_file()


def test_scenarios_follow_the_launch_type() -> None:
    for af in AIRFRAMES.values():
        assert ("hand_launch" in af.scenarios) == (af.launch == "hand")
        assert {"approach", "loiter", "ground_wind"} <= set(af.scenarios)
        assert (af.landing == "wheels") == bool(af.wheel_names)


def test_unknown_airframe_lists_the_valid_names() -> None:
    with pytest.raises(
        FwlandError, match=r"unknown airframe 'cessna'.*aerosonde, skywalker_x8, zagi"
    ):
        get_airframe("cessna")


def test_contact_property_uses_gear_for_wheels_and_contact_for_structure() -> None:
    af = get_airframe("aerosonde")
    assert contact_property(af, 1, "WOW") == "gear/unit[1]/WOW"
    assert contact_property(af, 3, "WOW") == "contact/unit[3]/WOW"


def test_aircraft_dir_env_override(monkeypatch: pytest.MonkeyPatch, tmp_path: Path) -> None:
    monkeypatch.setenv(AIRCRAFT_DIR_ENV, str(tmp_path))
    assert aircraft_dir() == tmp_path.resolve()
    monkeypatch.setenv(AIRCRAFT_DIR_ENV, str(tmp_path / "missing"))
    with pytest.raises(FwlandError, match=r"FWLAND_AIRCRAFT_DIR=.*is not a directory"):
        aircraft_dir()


def test_aircraft_dir_defaults_to_the_checkout(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.delenv(AIRCRAFT_DIR_ENV, raising=False)
    assert (aircraft_dir() / "skywalker_x8" / "skywalker_x8.xml").is_file()
    assert aircraft_dir().is_absolute()
